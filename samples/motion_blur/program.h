// The motion_blur program around the technique (main.cpp holds its flags): the time samples
// the flags make, the default scene, and the judging of the frame against the exact image
// integrated over the shutter with the same weights, and against what a correct GL must give
// for this very technique, --static-opt's optimisation and the accumulation path included.
#pragma once

#include "app/sample_app.h"
#include "core/errors.h"
#include "motion_blur/sample_scenes.h"
#include "motion_blur/technique.h"
#include "patterns/patterns.h"
#include "reference/motion.h"
#include "reference/reference.h"
#include "scene/motion_parts.h"
#include "scene/scene.h"

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

namespace aa::motion_blur::program {

// The flags as given: the time samples and the static-scene optimisation are made of them at
// run time, where a bad value is refused naming its flag.
struct Flags {
    int samples = 8, slabs = 64, frame = 0;
    double shutter = 1.0;
    std::uint64_t seed = 1;
    std::string weights = "box", pattern, static_opt = "none", accum = "auto";
};

// The default scene (scenes/rolling.json, compiled in): a wheel rolling and a square sliding
// over black, beside still parts.
inline Scene default_scene() {
    return parse_scene(std::string(scenes::text("rolling")),
                       "samples/motion_blur/scenes/rolling.json");
}

// ---- The time samples -----------------------------------------------------------------------

// Each time sample's spatial offset: --pattern's positions, or none (the pixel centre). The
// optimisations draw the static scene once, at the pixel centres: a pattern would jitter only
// the moving part, and the two halves would not match.
inline std::vector<glm::dvec2> spatial_offsets(const Flags& f, StaticOpt opt) {
    if (f.pattern.empty()) return {};
    if (opt != StaticOpt::None)
        throw BadInput("--pattern: needs --static-opt none (the static scene is drawn "
                       "once, at the pixel centres)");
    check_pattern_count(f.pattern, f.samples);
    return make_pattern(f.pattern, f.samples, f.seed).positions;
}

// ---- The prediction -------------------------------------------------------------------------

// What GL_RETURN gives on Mesa's legacy path: the 16-bit accumulation buffer does not saturate
// (gl/accumulator.md), so a sum above 1 (the book's `accum` adds moving colour to static
// colour) wraps around by 65536/32767 before GL_RETURN clamps it to [0, 1].
inline Image legacy_return(Image im) {
    for (float& v : im.rgba) {
        if (v > 1.0f) v -= float(65536.0 / 32767.0);
        v = std::clamp(v, 0.0f, 1.0f);
    }
    return im;
}

inline Image sum(const Image& a, const Image& b) {
    Image out = a;
    for (std::size_t i = 0; i < out.rgba.size(); ++i)
        out.rgba[i] += b.rgba[i];
    return out;
}

// The emulation of what `opt` draws: the whole scene at every time sample; the static scene
// loaded once at the pixel centres plus the moving parts on black; or the moving parts drawn
// over the static ones restored at each time sample.
inline Image emulated(const Scene& scene, StaticOpt opt, const std::vector<ref::Sample>& passes,
                      const ref::EmulateOptions& eo) {
    switch (opt) {
    case StaticOpt::Accum: {
        const ref::Sample load[] = {{{0.5, 0.5}, 1.0, 0.0}};
        return sum(ref::render_emulated(motion_part(scene, false), load, eo),
                   ref::render_emulated(moving_on_black(scene), passes, eo));
    }
    case StaticOpt::Restore:
        return ref::render_emulated(static_first(scene), passes, eo);
    case StaticOpt::None:
        break;
    }
    return ref::render_emulated(scene, passes, eo);
}

// The prediction where the emulation has this context's rules, and on the legacy path its
// wrap-around and the tolerance its 16-bit truncation needs (one sum per time sample, and the
// GL_LOAD of the static scene).
inline void predict(const SampleApp& app, gl::Context& ctx, const Scene& scene, StaticOpt opt,
                    const std::vector<ref::Sample>& passes, bool legacy, Outcome& out) {
    const gl::DrawTarget target = legacy ? gl::DrawTarget::DefaultFramebuffer : gl::DrawTarget::Fbo;
    if (auto eo = app.emulation(ctx, target, ref::Geometry::Jittered))
        out.prediction = emulated(scene, opt, passes, *eo);
    if (!legacy) return;
    if (out.prediction) out.prediction = legacy_return(std::move(*out.prediction));
    out.prediction_tolerance +=
        gl::legacy_truncation_bound(int(passes.size()) + (opt == StaticOpt::Accum));
}

// ---- The run --------------------------------------------------------------------------------

inline int run(SampleApp& app, const Flags& f) {
    const ref::ShutterWeights weights = ref::ShutterWeights::parse(f.weights, "--time-weights");
    Settings settings;
    settings.static_opt = parse_static_opt(f.static_opt);
    const StaticOpt opt = settings.static_opt;
    const std::vector<ref::Sample> passes =
        ref::shutter_samples(f.samples, weights, spatial_offsets(f, opt));
    if (!(f.shutter > 0)) throw BadInput("--shutter: expected a fraction in (0, 1], got 0");
    const Scene scene = f.frame == 0 && f.shutter == 1.0
                            ? app.scene(default_scene)
                            : ref::shutter_scene(app.scene(default_scene), f.frame, f.shutter);
    settings.time_samples = passes;
    settings.accum = gl::parse_accum_path(f.accum);

    // GL memory per pixel as accum_jitter's (README there, "Limits"), plus for restore the
    // saved RGBA8 colour and depth/stencil (8 B). Auto takes a float path here (no
    // accumulation buffer is asked for).
    const bool legacy = settings.accum == gl::AccumPath::Legacy;
    const double restore_bytes = opt == StaticOpt::Restore ? 8.0 : 0.0;
    const FrameNeeds needs{scene.width, scene.height, (legacy ? 32.0 : 124.0) + restore_bytes,
                           legacy ? 0 : scene.width, legacy ? 0 : scene.height};
    auto ctx = app.context(scene, needs, legacy);
    Technique technique(*ctx, scene, settings);

    Outcome out;
    out.technique = "motion_blur";
    out.settings = {{"time_weights", weights.name() == "steps" ? f.weights : weights.name()},
                    {"static_opt", f.static_opt},
                    {"accum", gl::to_string(technique.accum_path())}, // auto resolved
                    {"pattern", f.pattern.empty() ? "centre" : f.pattern}};
    if (f.seed != 1) out.settings["seed"] = f.seed;
    if (f.slabs != 64) out.settings["shutter_slabs"] = f.slabs;
    if (f.frame != 0) out.settings["frame"] = f.frame;
    if (f.shutter != 1.0) out.settings["shutter"] = f.shutter;
    out.samples_per_pixel = f.samples;
    out.frame_ms = app.time_frames([&] { out.image = technique.frame(); });

    ref::ExactResult exact = ref::render_exact_over_shutter(
        scene, weights, {.threads = app.options().threads, .slabs = f.slabs});
    out.reference = std::move(exact.image);
    out.edge_mask = std::move(exact.edge_mask);
    out.reference_kind = "exact-shutter-" + weights.name();
    predict(app, *ctx, scene, opt, passes, legacy, out);
    return app.finish(out, scene, *ctx);
}

} // namespace aa::motion_blur::program
