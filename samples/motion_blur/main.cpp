// motion_blur — motion blur with the accumulation buffer (book section 10.7.1): the technique
// (the time loop and --static-opt's static-scene optimisations) is technique.cpp; this program
// maps its flags to Settings and judges the frame against the shutter-integrated reference.
#include "app/sample_app.h"
#include "app/tool_main.h"
#include "core/errors.h"
#include "motion_blur/sample_scenes.h"
#include "motion_blur/technique.h"
#include "patterns/patterns.h"
#include "reference/motion.h"
#include "reference/reference.h"
#include "scene/motion_parts.h"
#include "scene/scene.h"

#include <algorithm>
#include <string>

using namespace aa;
using aa::motion_blur::StaticOpt;

namespace {

// The default scene (scenes/rolling.json, compiled in): a wheel rolling and a square sliding
// over black, beside still parts.
Scene default_scene() {
    return parse_scene(std::string(motion_blur::scenes::text("rolling")),
                       "samples/motion_blur/scenes/rolling.json");
}

void check_pattern_count(const std::string& pattern, int samples) {
    const std::vector<int> counts = pattern_counts(pattern);
    if (counts.empty() || std::find(counts.begin(), counts.end(), samples) != counts.end()) return;
    throw BadInput("--samples " + std::to_string(samples) + ": pattern '" + pattern +
                   "' has sets of " + pattern_count_list(pattern) + " samples");
}

// What GL_RETURN gives on Mesa's legacy path: the 16-bit accumulation buffer does not saturate
// (gl/accumulator.md), so a sum above 1 (the book's `accum` adds moving colour to static
// colour) wraps around by 65536/32767 before GL_RETURN clamps it to [0, 1].
Image legacy_return(Image im) {
    for (float& v : im.rgba) {
        if (v > 1.0f) v -= float(65536.0 / 32767.0);
        v = std::clamp(v, 0.0f, 1.0f);
    }
    return im;
}

Image sum(const Image& a, const Image& b) {
    Image out = a;
    for (std::size_t i = 0; i < out.rgba.size(); ++i)
        out.rgba[i] += b.rgba[i];
    return out;
}

} // namespace

// Everything built anew on each call: `--batch` runs it many times in one process.
static int run_program(int argc, char** argv) {
    SampleApp app("motion_blur", "Motion blur with the accumulation buffer (book 10.7.1)");
    int samples = 8, slabs = 64, frame = 0;
    double shutter = 1.0;
    std::uint64_t seed = 1;
    std::string weights_text = "box", pattern_name, static_name = "none", accum_name = "auto";
    app.cli()
        .add_option("--samples", samples, "time samples t_k = (k + 0.5) / N over the shutter")
        ->capture_default_str()
        ->check(IntegerIn(1, kMaxPatternCount));
    app.cli()
        .add_option("--time-weights", weights_text,
                    "box (1/N each), accelerate (decreasing, density 2(1-t)), decelerate "
                    "(increasing, 2t), or a list w1,w2,... of slab weights (normalised)")
        ->capture_default_str();
    app.cli()
        .add_option("--pattern", pattern_name,
                    "a sample pattern giving each time sample one spatial offset (default: every "
                    "time sample at the pixel centre)")
        ->check(CLI::IsMember(pattern_names()));
    app.cli()
        .add_option("--seed", seed, "seed of the seeded patterns (jittered, rooks)")
        ->check(CLI::Range(std::uint64_t(1), std::uint64_t(1) << 53));
    app.cli()
        .add_option("--static-opt", static_name,
                    "none (redraw everything), accum (the book's LOAD/ACCUM/RETURN steps) or "
                    "restore (static colour and depth saved once, restored per time sample)")
        ->capture_default_str()
        ->check(CLI::IsMember({"none", "accum", "restore"}));
    app.cli()
        .add_option("--accum", accum_name,
                    "legacy (glAccum; OSMesa only), fbo (float FBO read with imageLoad, GL 4.2), "
                    "fbo-blend (float FBO summed by blending, GL 3.0; the same bits as fbo) or "
                    "auto (fbo where the context has GL 4.2, else fbo-blend; --json names it)")
        ->capture_default_str()
        ->check(CLI::IsMember(gl::accum_path_names()));
    app.cli()
        .add_option("--shutter-slabs", slabs,
                    "slabs of the reference's time integral (midpoint rule; README)")
        ->capture_default_str()
        ->check(IntegerIn(1, 4096));

    app.cli()
        .add_option("--frame", frame,
                    "frame F of an animation: the scene's motion is the motion per frame "
                    "interval, and this frame's shutter opens at time F")
        ->capture_default_str()
        ->check(IntegerIn(0, 1000000));
    app.cli()
        .add_option("--shutter", shutter,
                    "the part of the frame interval the shutter is open, in (0, 1]")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 1.0));
    app.cli().footer("Without --scene or --builtin: a rolling wheel and a sliding square.");
    return app.run(argc, argv, [&](SampleApp& app) {
        const ref::ShutterWeights weights =
            ref::ShutterWeights::parse(weights_text, "--time-weights");
        motion_blur::Settings settings;
        settings.static_opt = motion_blur::parse_static_opt(static_name);
        const StaticOpt opt = settings.static_opt;
        std::vector<glm::dvec2> positions;
        if (!pattern_name.empty()) {
            // The optimisations draw the static scene once, at the pixel centres: a pattern
            // would jitter only the moving part, and the two halves would not match.
            if (opt != StaticOpt::None)
                throw BadInput("--pattern: needs --static-opt none (the static scene is drawn "
                               "once, at the pixel centres)");
            check_pattern_count(pattern_name, samples);
            positions = make_pattern(pattern_name, samples, seed).positions;
        }
        const std::vector<ref::Sample> passes = ref::shutter_samples(samples, weights, positions);
        if (!(shutter > 0)) throw BadInput("--shutter: expected a fraction in (0, 1], got 0");
        const Scene scene = frame == 0 && shutter == 1.0
                                ? app.scene(default_scene)
                                : ref::shutter_scene(app.scene(default_scene), frame, shutter);
        settings.time_samples = passes;
        settings.accum = gl::parse_accum_path(accum_name);

        // GL memory per pixel as accum_jitter's (README there, "Limits"), plus for restore the
        // saved RGBA8 colour and depth/stencil (8 B). Auto takes a float path here (no
        // accumulation buffer is asked for).
        const bool legacy = settings.accum == gl::AccumPath::Legacy;
        const double restore_bytes = opt == StaticOpt::Restore ? 8.0 : 0.0;
        const FrameNeeds needs{scene.width, scene.height, (legacy ? 32.0 : 124.0) + restore_bytes,
                               legacy ? 0 : scene.width, legacy ? 0 : scene.height};
        auto ctx = app.context(scene, needs, legacy);
        motion_blur::Technique technique(*ctx, scene, settings);

        Outcome out;
        out.technique = "motion_blur";
        out.settings = {{"time_weights", weights.name() == "steps" ? weights_text : weights.name()},
                        {"static_opt", static_name},
                        {"accum", gl::to_string(technique.accum_path())}, // auto resolved
                        {"pattern", pattern_name.empty() ? "centre" : pattern_name}};
        if (seed != 1) out.settings["seed"] = seed;
        if (slabs != 64) out.settings["shutter_slabs"] = slabs;
        if (frame != 0) out.settings["frame"] = frame;
        if (shutter != 1.0) out.settings["shutter"] = shutter;
        out.samples_per_pixel = samples;
        out.frame_ms = app.time_frames([&] { out.image = technique.frame(); });

        // The ideal image: the exact one integrated over the shutter with the same weights.
        ref::ExactResult exact = ref::render_exact_over_shutter(
            scene, weights, {.threads = app.options().threads, .slabs = slabs});
        out.reference = std::move(exact.image);
        out.edge_mask = std::move(exact.edge_mask);
        out.reference_kind = "exact-shutter-" + weights.name();

        // What a correct GL must give for this very technique, optimisation included.
        const gl::DrawTarget target =
            legacy ? gl::DrawTarget::DefaultFramebuffer : gl::DrawTarget::Fbo;
        if (auto eo = app.emulation(*ctx, target, ref::Geometry::Jittered)) {
            switch (opt) {
            case StaticOpt::None:
                out.prediction = ref::render_emulated(scene, passes, *eo);
                break;
            case StaticOpt::Accum: {
                const ref::Sample load[] = {{{0.5, 0.5}, 1.0, 0.0}};
                out.prediction = sum(ref::render_emulated(motion_part(scene, false), load, *eo),
                                     ref::render_emulated(moving_on_black(scene), passes, *eo));
                break;
            }
            case StaticOpt::Restore:
                out.prediction = ref::render_emulated(static_first(scene), passes, *eo);
                break;
            }
        }
        if (legacy && out.prediction) out.prediction = legacy_return(std::move(*out.prediction));
        if (legacy)
            out.prediction_tolerance +=
                gl::legacy_truncation_bound(int(passes.size()) + (opt == StaticOpt::Accum));

        return app.finish(out, scene, *ctx);
    });
}

int main(int argc, char** argv) {
    return program_main(argc, argv, run_program);
}
