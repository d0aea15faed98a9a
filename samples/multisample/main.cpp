// multisample — full-scene antialiasing by multisampling (book section 10.2.3).
//
// The scene is drawn ONCE into a framebuffer that keeps N colour and depth samples per pixel,
// at positions the driver chooses; a primitive covers each sample it contains, and the
// fragment's colour is stored in every covered sample. The resolve (glBlitFramebuffer into a
// single-sampled target) averages each pixel's samples: a box filter over the pixel. Unlike
// accumulation the geometry is not moved: the samples are.
#include "app/sample_app.h"
#include "app/tool_main.h"
#include "core/errors.h"
#include "gl/framebuffer.h"
#include "gl/functions.h"
#include "gl/scene_renderer.h"
#include "reference/reference.h"
#include "scene/builtin.h"

#include <string>
#include <vector>

using namespace aa;

namespace {

// The largest --samples the flag accepts; what the driver grants is checked at run time.
constexpr int kMaxAskedSamples = 256;

// The samples the resolve averages, as the reference's emulation takes them: the driver's
// positions, equal weights. A single-sampled target (GL_SAMPLES 0) samples the pixel centre.
std::vector<ref::Sample> resolve_samples(const std::vector<glm::vec2>& positions) {
    std::vector<ref::Sample> samples;
    if (positions.empty()) return {ref::Sample{{0.5, 0.5}, 1.0, 0.0}};
    for (const glm::vec2& p : positions)
        samples.push_back({glm::dvec2(p), 1.0 / double(positions.size()), 0.0});
    return samples;
}

} // namespace

int main(int argc, char** argv) {
    SampleApp app("multisample", "Multisample antialiasing, resolved by blit (book 10.2.3)");
    int samples = 4;
    app.cli()
        .add_option("--samples", samples,
                    "samples per pixel asked of the driver (it may grant another count; "
                    "1 = single-sampled); above GL_MAX_SAMPLES: SKIP")
        ->capture_default_str()
        ->check(IntegerIn(1, kMaxAskedSamples));

    app.cli().footer("Without --scene or --builtin: the built-in scene 'perspective'.");
    return app.run(argc, argv, [&](SampleApp& app) {
        const Scene scene = app.scene([] { return builtin_scene("perspective"); });

        // GL memory per pixel (estimated from the formats, not measured): N samples of RGBA8
        // colour and depth24/stencil8 (8 B each), the single-sampled resolve target (4 B).
        const FrameNeeds needs{scene.width, scene.height, 8.0 * samples + 4.0, 0, 0};
        auto ctx = app.context(scene, needs);
        const int max_samples = gl::max_samples(*ctx);
        if (samples > 1 && samples > max_samples)
            throw Unavailable("--samples " + std::to_string(samples) +
                              ": the driver's GL_MAX_SAMPLES is " + std::to_string(max_samples));
        gl::SceneRenderer renderer(*ctx, scene);
        gl::Framebuffer msaa(*ctx, {.width = scene.width,
                                    .height = scene.height,
                                    .samples = samples,
                                    .color = gl::ColorFormat::RGBA8,
                                    .depth = true});
        gl::Framebuffer resolved(*ctx, {.width = scene.width,
                                        .height = scene.height,
                                        .samples = 1,
                                        .color = gl::ColorFormat::RGBA8,
                                        .depth = false});
        const std::vector<glm::vec2> positions = gl::sample_positions(msaa);
        const gl::Functions& gl = ctx->gl();

        // --- The technique: one pass into the multisampled target, then a box resolve. ---
        auto render_frame = [&] {
            msaa.bind();
            gl.Enable(GL_MULTISAMPLE);
            renderer.clear(scene);
            renderer.draw();
            // The resolve: every pixel's samples averaged into the single-sampled target.
            gl.BindFramebuffer(GL_READ_FRAMEBUFFER, msaa.id());
            gl.BindFramebuffer(GL_DRAW_FRAMEBUFFER, resolved.id());
            gl.BlitFramebuffer(0, 0, scene.width, scene.height, 0, 0, scene.width, scene.height,
                               GL_COLOR_BUFFER_BIT, GL_NEAREST);
            ctx->check();
            return resolved.read_rgba();
        };
        // ------------------------------------------------------------------------------------

        const std::vector<ref::Sample> emulated = resolve_samples(positions);
        nlohmann::json where = nlohmann::json::array();
        for (const ref::Sample& s : emulated)
            where.push_back({s.position.x, s.position.y});

        Outcome out;
        out.technique = "multisample";
        out.settings = {{"samples_asked", samples},
                        {"samples_granted", int(emulated.size())},
                        {"sample_positions", where}};
        out.samples_per_pixel = int(emulated.size());
        out.frame_ms = app.time_frames([&] { out.image = render_frame(); });

        // The ideal image (exact box), and what a correct GL must output: the same scene point
        // sampled at the driver's positions, the geometry fixed, the fill rule measured in an
        // FBO, each sample stored as RGBA8 and the samples averaged with equal weights.
        app.set_reference(out, scene, Filter::box());
        if (auto eo = app.emulation(*ctx, gl::DrawTarget::Fbo, ref::Geometry::Fixed))
            out.prediction = ref::render_emulated(scene, emulated, *eo);
        // Tolerance and fraction: the suite's defaults (Outcome, issue 3: 2/255 on 99% of the
        // pixels), one 8-bit step for the samples' storage and one for the resolve's rounding.

        return app.finish(out, scene, *ctx);
    });
}
