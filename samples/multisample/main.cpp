// multisample — full-scene antialiasing by multisampling (book section 10.2.3): the technique
// (the multisampled target, its coverage controls and resolves, --passes' accumulation) is
// technique.cpp; this program maps its flags to Settings and judges the frame. --grating and
// --sprite draw the studies' procedural surfaces instead of the scene.
#include "app/sample_app.h"
#include "app/tool_main.h"
#include "core/errors.h"
#include "gl/grating_surface.h"
#include "gl/sprite_surface.h"
#include "multisample/pass_offsets.h"
#include "multisample/technique.h"
#include "reference/procedural.h"
#include "reference/reference.h"
#include "scene/builtin.h"

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

using namespace aa;
using namespace aa::multisample;

namespace {

// The largest --samples the flag accepts; what the driver grants is checked at run time.
constexpr int kMaxAskedSamples = 256;
// The largest --passes: 16 passes of 4 samples make 64 positions.
constexpr int kMaxPasses = 16;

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

// What the sample mask does to the prediction: sample s of every pass (index s of the driver's
// positions; the blit's samples are pass-major, N to a pass) is written only when bit s is set,
// and a sample not written keeps the clear colour.
Image masked_prediction(const Scene& scene, std::vector<ref::Sample> samples, int n, unsigned mask,
                        const ref::EmulateOptions& options) {
    double kept_background = 0.0;
    std::vector<ref::Sample> written;
    for (std::size_t k = 0; k < samples.size(); ++k) {
        if (mask >> (k % n) & 1u)
            written.push_back(samples[k]);
        else
            kept_background += samples[k].weight;
    }
    Image image = written.empty() ? Image(scene.width, scene.height)
                                  : ref::render_emulated(scene, written, options);
    // The clear colour as the RGBA8 samples store it.
    glm::dvec4 bg = scene.background;
    if (options.pass_quantization_bits == 8)
        for (int c = 0; c < 4; ++c)
            bg[c] = quantize8(float(bg[c]));
    for (std::size_t i = 0; i < image.rgba.size(); ++i)
        image.rgba[i] += float(kept_background * bg[int(i % 4)]);
    return image;
}

} // namespace

// Everything built anew on each call: `--batch` runs it many times in one process.
static int run_program(int argc, char** argv) {
    SampleApp app("multisample",
                  "Multisample antialiasing, resolved by blit or shader (book 10.2.3)");
    Settings st; // the flags below write its fields
    int& samples = st.samples;
    std::string& resolve = st.resolve;
    int& passes = st.passes;
    CoverageControls& controls = st.controls;
    std::string& smooth = st.smooth_flags;
    bool& sample_shading = st.sample_shading;
    std::optional<double> grating_period;
    bool sprite_demo = false;
    std::optional<unsigned> shader_mask;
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
    app.cli()
        .add_option("--passes", passes,
                    "K > 1: K jittered passes of the multisampled target, resolved by blit and "
                    "accumulated (float FBO), K x N positions per pixel")
        ->capture_default_str()
        ->check(IntegerIn(1, kMaxPasses));
    app.cli()
        .add_option("--sample-mask", controls.sample_mask,
                    "glSampleMaski(0, MASK) during the draw: bit s lets sample s be written")
        ->check(CLI::Range(1u, 0xffffffffu));
    app.cli()
        .add_option("--sample-coverage", controls.sample_coverage,
                    "glSampleCoverage(V) during the draw (no prediction: the driver picks the "
                    "samples)")
        ->check(CLI::Range(0.0, 1.0));
    app.cli()
        .add_option("--smooth-flags", smooth,
                    "off, during (GL_*_SMOOTH on through the draw) or before (on and off again "
                    "before it): neither may change the image")
        ->capture_default_str()
        ->check(CLI::IsMember({"off", "during", "before"}));
    app.cli()
        .add_option("--grating", grating_period,
                    "interior aliasing: draw a cosine grating of this period (px, 30 degrees) "
                    "over the window instead of the scene, judged against its exact average")
        ->check(CLI::Range(0.5, 1e6));
    app.cli().add_flag("--sample-shading", sample_shading,
                       "GL_SAMPLE_SHADING with glMinSampleShading(1): shade once per sample");
    app.cli().add_flag("--sprite", sprite_demo,
                       "draw a soft-edged round sprite (alpha 1 to 0 across a wide band) over the "
                       "window instead of the scene: the coverage demos' surface");
    app.cli()
        .add_option("--shader-sample-mask", shader_mask,
                    "with --sprite: its fragment shader writes gl_SampleMask[0] = MASK")
        ->check(CLI::Range(1u, 0x7fffffffu));
    app.cli().add_flag("--alpha-to-coverage", controls.alpha_to_coverage,
                       "GL_SAMPLE_ALPHA_TO_COVERAGE during the draw (no prediction)");

    app.cli().footer("Without --scene or --builtin: the built-in scene 'perspective'.");
    return app.run(argc, argv, [&](SampleApp& app) {
        const Scene scene = app.scene([] { return builtin_scene("perspective"); });
        const Filter filter = resolve_filter(resolve);
        const bool shader_resolve = resolve != "blit";
        if (shader_resolve && samples < 2)
            throw BadInput("--resolve " + resolve +
                           ": a shader resolve reads the samples of a multisampled target, and "
                           "--samples 1 asks for none (ask 2 or more, or use --resolve blit)");
        if (shader_resolve && passes > 1)
            throw BadInput("--passes " + std::to_string(passes) + " with --resolve " + resolve +
                           ": accumulated passes are resolved by blit (use --resolve blit)");
        if (controls.any() && samples < 2)
            throw BadInput("--sample-mask, --sample-coverage and --alpha-to-coverage act on the "
                           "samples of a multisampled target: --samples 1 asks for none");
        if (controls.sample_mask && shader_resolve)
            throw BadInput("--sample-mask with --resolve " + resolve +
                           ": the masked prediction is made for the blit (use --resolve blit)");
        if (!controls.predictable() && app.options().check)
            throw BadInput("--check with --sample-coverage or --alpha-to-coverage: which "
                           "samples the driver covers is its own choice, so nothing predicts it");
        if (grating_period && (shader_resolve || passes > 1 || controls.any()))
            throw BadInput("--grating: the interior-aliasing study is drawn once and resolved by "
                           "blit (no --resolve filter, --passes or coverage controls)");
        if (shader_mask && !sprite_demo)
            throw BadInput("--shader-sample-mask: the mask is written by the sprite's shader "
                           "(add --sprite)");
        if (sprite_demo && (grating_period || shader_resolve || passes > 1))
            throw BadInput("--sprite: the coverage demo is drawn once and resolved by blit (no "
                           "--grating, --resolve filter or --passes)");
        if ((shader_mask && controls.any()) || (sprite_demo && controls.sample_mask))
            throw BadInput("--shader-sample-mask with --sample-mask, --sample-coverage or "
                           "--alpha-to-coverage: one coverage control at a time");
        if (shader_mask && samples < 2)
            throw BadInput("--shader-sample-mask acts on the samples of a multisampled target: "
                           "--samples 1 asks for none");
        const int apron = gl::msaa_resolve_apron(filter);
        const int target_w = scene.width + 2 * apron, target_h = scene.height + 2 * apron;

        // GL memory per output pixel (estimated from the formats, not measured): N samples of
        // RGBA8 colour and depth24/stencil8 (8 B each) over the apron'd target, and the
        // resolve's target: RGBA8 for the blit, RGBA32F for the shader (16 B).
        const double apron_share =
            double(target_w) * target_h / (double(scene.width) * scene.height);
        // With --passes, the accumulator's float FBO path besides (accum_jitter's 124 B).
        const bool floats = shader_resolve || passes > 1;
        const FrameNeeds needs{target_w, target_h,
                               8.0 * samples * apron_share + (shader_resolve ? 16.0 : 4.0) +
                                   (passes > 1 ? 124.0 : 0.0),
                               floats ? scene.width : 0, floats ? scene.height : 0};
        auto ctx = app.context(scene, needs);
        // The interior-aliasing surface, 30 degrees so that neither axis lines up with it.
        const ref::Grating grating = ref::Grating::stripes(grating_period.value_or(1.0), 30.0);
        std::optional<gl::GratingSurface> surface;
        if (grating_period) surface.emplace(*ctx, grating);
        // The sprite of the coverage demos: centred, alpha 1/2 at 0.3 of the smaller side, the
        // soft band 0.3 of it wide, so alpha ramps over tens of pixels.
        const double side = std::min(scene.width, scene.height);
        const gl::Sprite sprite{{scene.width / 2.0, scene.height / 2.0}, 0.3 * side, 0.3 * side};
        std::optional<gl::SpriteSurface> sprite_surface;
        if (sprite_demo) sprite_surface.emplace(*ctx, sprite, shader_mask);
        if (surface) st.surface = [&](int w, int h) { surface->draw(w, h); };
        if (sprite_surface) st.surface = [&](int w, int h) { sprite_surface->draw(w, h); };
        PassOffsets jitter;
        st.pass_offsets = [&](const std::vector<glm::vec2>& driver, int k) {
            jitter = multisample::pass_offsets(driver, k);
            return jitter.offsets;
        };
        Technique technique(*ctx, scene, st);
        const std::vector<glm::vec2>& positions = technique.sample_positions();

        std::vector<ref::Sample> emulated = resolve_samples(positions, filter);
        if (passes > 1) {
            emulated.clear();
            for (const glm::dvec2& q : jitter.positions)
                emulated.push_back({q, 1.0 / double(jitter.positions.size()), 0.0});
        }
        nlohmann::json where = nlohmann::json::array();
        for (const glm::vec2& p : positions)
            where.push_back({p.x, p.y});
        const int granted = std::max<int>(1, int(positions.size()));

        Outcome out;
        out.technique = "multisample";
        out.settings = {
            {"samples_asked", samples},
            {"samples_granted", granted},
            {"sample_positions", positions.empty() ? nlohmann::json::array({{0.5, 0.5}}) : where},
            {"resolve", resolve},
            {"filter", filter.name()}};
        if (passes > 1) {
            nlohmann::json offsets = nlohmann::json::array(), all = nlohmann::json::array();
            for (const glm::dvec2& o : jitter.offsets)
                offsets.push_back({o.x, o.y});
            for (const glm::dvec2& q : jitter.positions)
                all.push_back({q.x, q.y});
            out.settings["passes"] = passes;
            out.settings["accum"] = gl::to_string(technique.accum_path());
            out.settings["pass_offsets"] = offsets;
            out.settings["effective_positions"] = all;
            out.settings["pattern_edge_rms"] = jitter.edge.rms;
        }
        if (controls.sample_mask) out.settings["sample_mask"] = *controls.sample_mask;
        if (controls.sample_coverage) out.settings["sample_coverage"] = *controls.sample_coverage;
        if (controls.alpha_to_coverage) out.settings["alpha_to_coverage"] = true;
        if (smooth != "off") out.settings["smooth_flags"] = smooth;
        if (sample_shading) out.settings["sample_shading"] = true;
        if (grating_period) out.settings["grating_period"] = *grating_period;
        if (sprite_demo) out.settings["sprite"] = true;
        if (shader_mask) out.settings["shader_sample_mask"] = *shader_mask;
        out.samples_per_pixel = granted * passes;
        out.frame_ms = app.time_frames([&] { out.image = technique.frame(); });

        // The ideal image (exact box, or filtered for tent and Gaussian), and what a correct GL
        // must output: the scene point sampled at the driver's positions in this pixel and its
        // neighbours, the geometry fixed, the fill rule measured in an FBO, each sample stored
        // as RGBA8, then weighted as the resolve weights them.
        if (grating_period) { // the grating's exact average, and shading at centre or samples
            out.reference = ref::render_grating(grating, scene.width, scene.height);
            out.reference_kind = "exact-grating";
            out.edge_mask.assign(std::size_t(scene.width) * scene.height, 0); // no edges
            std::vector<glm::dvec2> shaded_at{{0.5, 0.5}};
            if (sample_shading && !positions.empty())
                shaded_at.assign(positions.begin(), positions.end());
            out.prediction =
                ref::render_grating_sampled(grating, scene.width, scene.height, shaded_at, true);
            return app.finish(out, scene, *ctx);
        }
        if (sprite_demo) {
            // The ideal: the sprite blended OVER the background with its alpha (what blending,
            // which alpha-to-coverage stands in for, would show), alpha channel as OVER leaves
            // it. The prediction, where one exists: w of the N samples written (all, or the
            // shader mask's), each with white and the sprite's alpha at the pixel centre in
            // RGBA8, the others keeping the clear colour.
            const glm::dvec4 bg = scene.background;
            int written = granted;
            if (shader_mask) {
                written = 0;
                for (int k = 0; k < granted; ++k)
                    written += (*shader_mask >> k) & 1;
            }
            out.reference = Image(scene.width, scene.height);
            Image predicted(scene.width, scene.height);
            for (int j = 0; j < scene.height; ++j)
                for (int i = 0; i < scene.width; ++i) {
                    const double a = sprite.alpha({i + 0.5, j + 0.5});
                    const glm::dvec3 over = a + (1 - a) * glm::dvec3(bg);
                    out.reference.set(i, j, glm::vec4(glm::dvec4(over, a * a + (1 - a) * bg.a)));
                    const double w = double(written) / granted, aq = quantize8(float(a));
                    glm::dvec4 q;
                    for (int c = 0; c < 4; ++c)
                        q[c] = quantize8(float(bg[c]));
                    predicted.set(i, j, glm::vec4(w * glm::dvec4(1, 1, 1, aq) + (1 - w) * q));
                }
            out.reference_kind = "sprite-over";
            out.edge_mask.assign(std::size_t(scene.width) * scene.height, 0);
            if (controls.predictable()) out.prediction = std::move(predicted);
            return app.finish(out, scene, *ctx);
        }
        app.set_reference(out, scene, filter);
        auto eo = app.emulation(*ctx, gl::DrawTarget::Fbo, ref::Geometry::Fixed);
        if (eo && controls.sample_mask)
            out.prediction =
                masked_prediction(scene, emulated, granted, *controls.sample_mask, *eo);
        else if (eo && controls.predictable())
            out.prediction = ref::render_emulated(scene, emulated, *eo);
        // Tolerance and fraction: the suite's defaults (Outcome, issue 3: 2/255 on 99% of the
        // pixels), one 8-bit step for the samples' storage and one for the resolve's rounding.

        return app.finish(out, scene, *ctx);
    });
}

int main(int argc, char** argv) {
    return program_main(argc, argv, run_program);
}
