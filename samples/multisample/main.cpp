// multisample — full-scene antialiasing by multisampling (book section 10.2.3).
//
// The scene is drawn ONCE into a framebuffer that keeps N colour and depth samples per pixel,
// at positions the driver chooses; a primitive covers each sample it contains, and the
// fragment's colour is stored in every covered sample. The resolve (glBlitFramebuffer into a
// single-sampled target) averages each pixel's samples: a box filter over the pixel. Unlike
// accumulation the geometry is not moved: the samples are.
//
// `--resolve` picks the resolve: `blit` (glBlitFramebuffer, the driver's box) or a shader that
// reads every sample of the pixel and of its neighbours (texelFetch on a multisample texture)
// and weights each by the reconstruction filter at its distance from the pixel centre: `box`
// (the blit's filter, as a shader), `tent` or `gaussian` (wider than a pixel; judged against
// the filtered reference). A wide filter needs the samples of pixels beyond the window's
// border, so the scene is drawn with that many pixels of apron on every side.
#include "app/sample_app.h"
#include "app/tool_main.h"
#include "core/errors.h"
#include "gl/framebuffer.h"
#include "gl/functions.h"
#include "gl/msaa_resolve.h"
#include "gl/scene_renderer.h"
#include "reference/reference.h"
#include "scene/builtin.h"
#include "scene/jitter.h"

#include <optional>

#include <string>
#include <vector>

using namespace aa;

namespace {

// The largest --samples the flag accepts; what the driver grants is checked at run time.
constexpr int kMaxAskedSamples = 256;

// The resolve's filter: blit and box are the pixel's own box; tent and Gaussian are the
// suite's filters (patterns/filter.h).
Filter resolve_filter(const std::string& resolve) {
    return resolve == "blit" ? Filter::box() : filter_from_name(resolve);
}

// The samples the resolve sums, as the reference's emulation takes them: every sample of the
// pixel and of its neighbours within the filter's reach, at the driver's positions, weighted by
// the filter at its offset from the pixel centre and normalised (the positions are the same in
// every pixel, so the weights are too). A single-sampled target samples the pixel centre.
std::vector<ref::Sample> resolve_samples(const std::vector<glm::vec2>& positions,
                                         const Filter& filter) {
    if (positions.empty()) return {ref::Sample{{0.5, 0.5}, 1.0, 0.0}};
    const int reach = gl::msaa_resolve_apron(filter);
    std::vector<ref::Sample> samples;
    double total = 0.0;
    for (int b = -reach; b <= reach; ++b)
        for (int a = -reach; a <= reach; ++a)
            for (const glm::vec2& p : positions) {
                const glm::dvec2 at = glm::dvec2(a, b) + glm::dvec2(p);
                const double w = filter.eval(at.x - 0.5, at.y - 0.5);
                if (w <= 0.0) continue;
                samples.push_back({at, w, 0.0});
                total += w;
            }
    for (ref::Sample& s : samples)
        s.weight /= total;
    return samples;
}

} // namespace

int main(int argc, char** argv) {
    SampleApp app("multisample", "Multisample antialiasing, resolved by blit or shader (book 10.2.3)");
    int samples = 4;
    std::string resolve = "blit";
    app.cli()
        .add_option("--samples", samples,
                    "samples per pixel asked of the driver (it may grant another count; "
                    "1 = single-sampled); above GL_MAX_SAMPLES: SKIP")
        ->capture_default_str()
        ->check(IntegerIn(1, kMaxAskedSamples));
    app.cli()
        .add_option("--resolve", resolve,
                    "blit (glBlitFramebuffer) or a shader resolve over the samples with the "
                    "box, tent or gaussian filter")
        ->capture_default_str()
        ->check(CLI::IsMember({"blit", "box", "tent", "gaussian"}));

    app.cli().footer("Without --scene or --builtin: the built-in scene 'perspective'.");
    return app.run(argc, argv, [&](SampleApp& app) {
        const Scene scene = app.scene([] { return builtin_scene("perspective"); });
        const Filter filter = resolve_filter(resolve);
        const bool shader_resolve = resolve != "blit";
        if (shader_resolve && samples < 2)
            throw BadInput("--resolve " + resolve +
                           ": a shader resolve reads the samples of a multisampled target, and "
                           "--samples 1 asks for none (ask 2 or more, or use --resolve blit)");
        const int apron = gl::msaa_resolve_apron(filter);
        const int target_w = scene.width + 2 * apron, target_h = scene.height + 2 * apron;

        // GL memory per output pixel (estimated from the formats, not measured): N samples of
        // RGBA8 colour and depth24/stencil8 (8 B each) over the apron'd target, and the
        // resolve's target: RGBA8 for the blit, RGBA32F for the shader (16 B).
        const double apron_share =
            double(target_w) * target_h / (double(scene.width) * scene.height);
        const FrameNeeds needs{target_w, target_h,
                               8.0 * samples * apron_share + (shader_resolve ? 16.0 : 4.0),
                               shader_resolve ? scene.width : 0, shader_resolve ? scene.height : 0};
        auto ctx = app.context(scene, needs);
        const int max_samples = gl::max_samples(*ctx);
        if (samples > 1 && samples > max_samples)
            throw Unavailable("--samples " + std::to_string(samples) +
                              ": the driver's GL_MAX_SAMPLES is " + std::to_string(max_samples));
        gl::SceneRenderer renderer(*ctx, scene);
        const Projection view = widened_projection(scene.projection, apron, scene.width,
                                                   scene.height);
        gl::Framebuffer msaa(*ctx, {.width = target_w,
                                    .height = target_h,
                                    .samples = samples,
                                    .color = gl::ColorFormat::RGBA8,
                                    .depth = true,
                                    .color_texture = shader_resolve});
        const std::vector<glm::vec2> positions = gl::sample_positions(msaa);
        std::optional<gl::Framebuffer> resolved;
        std::optional<gl::ShaderResolve> shader;
        if (shader_resolve)
            shader.emplace(*ctx, filter, positions, scene.width, scene.height);
        else
            resolved.emplace(*ctx, gl::FramebufferConfig{.width = scene.width,
                                                         .height = scene.height,
                                                         .samples = 1,
                                                         .color = gl::ColorFormat::RGBA8,
                                                         .depth = false});
        const gl::Functions& gl = ctx->gl();

        // --- The technique: one pass into the multisampled target, then the resolve. ---
        auto render_frame = [&] {
            msaa.bind();
            gl.Enable(GL_MULTISAMPLE);
            renderer.clear(scene);
            renderer.draw(view.matrix());
            if (shader) { // the filter-weighted sum over the samples of the pixel's neighbourhood
                shader->resolve(msaa);
                return shader->read();
            }
            // The blit: every pixel's samples averaged into the single-sampled target.
            gl.BindFramebuffer(GL_READ_FRAMEBUFFER, msaa.id());
            gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, resolved->id());
            gl.BlitFramebuffer(0, 0, scene.width, scene.height, 0, 0, scene.width, scene.height,
                               GL_COLOR_BUFFER_BIT, GL_NEAREST);
            ctx->check();
            return resolved->read_rgba();
        };
        // ------------------------------------------------------------------------------------

        const std::vector<ref::Sample> emulated = resolve_samples(positions, filter);
        nlohmann::json where = nlohmann::json::array();
        for (const glm::vec2& p : positions)
            where.push_back({p.x, p.y});
        const int granted = std::max<int>(1, int(positions.size()));

        Outcome out;
        out.technique = "multisample";
        out.settings = {{"samples_asked", samples},
                        {"samples_granted", granted},
                        {"sample_positions", positions.empty() ? nlohmann::json::array({{0.5, 0.5}})
                                                               : where},
                        {"resolve", resolve},
                        {"filter", filter.name()}};
        out.samples_per_pixel = granted;
        out.frame_ms = app.time_frames([&] { out.image = render_frame(); });

        // The ideal image (exact box, or filtered for tent and Gaussian), and what a correct GL
        // must output: the scene point sampled at the driver's positions in this pixel and its
        // neighbours, the geometry fixed, the fill rule measured in an FBO, each sample stored
        // as RGBA8, then weighted as the resolve weights them.
        app.set_reference(out, scene, filter);
        if (auto eo = app.emulation(*ctx, gl::DrawTarget::Fbo, ref::Geometry::Fixed))
            out.prediction = ref::render_emulated(scene, emulated, *eo);
        // Tolerance and fraction: the suite's defaults (Outcome, issue 3: 2/255 on 99% of the
        // pixels), one 8-bit step for the samples' storage and one for the resolve's rounding.

        return app.finish(out, scene, *ctx);
    });
}
