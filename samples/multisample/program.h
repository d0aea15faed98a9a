// The multisample program around the technique (main.cpp holds its flags): the combinations
// of flags it refuses, the GL memory it asks for, the procedural surfaces drawn instead of the
// scene (--grating, --sprite), and the judging of the frame. The ideal image is the exact box
// (or the tent or Gaussian filter's); what a correct GL must output is the scene point sampled
// at the driver's own positions in this pixel and its neighbours, the geometry fixed, the fill
// rule measured in an FBO, each sample stored as RGBA8, then weighted as the resolve weights
// them. The surfaces have their own exact images and predictions.
#pragma once

#include "app/sample_app.h"
#include "core/errors.h"
#include "gl/grating_surface.h"
#include "gl/sprite_surface.h"
#include "multisample/pass_offsets.h"
#include "multisample/technique.h"
#include "reference/procedural.h"
#include "reference/reference.h"
#include "scene/builtin.h"

#include <algorithm>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace aa::multisample::program {

// The largest --samples the flag accepts; what the driver grants is checked at run time.
constexpr int kMaxAskedSamples = 256;
// The largest --passes: 16 passes of 4 samples make 64 positions.
constexpr int kMaxPasses = 16;

// The flags: the technique's Settings, and the surfaces drawn instead of the scene.
struct Flags {
    Settings settings;
    std::optional<double> grating_period; // --grating
    bool sprite = false;                  // --sprite
    std::optional<unsigned> shader_mask;  // --shader-sample-mask
};

// ---- What is refused ------------------------------------------------------------------------

// Combinations that cannot be drawn or cannot be judged, each refused with the flags named.
inline void refuse_bad_combinations(const Flags& f, bool check) {
    const Settings& s = f.settings;
    const CoverageControls& c = s.controls;
    const bool shader_resolve = s.resolve != "blit";
    if (shader_resolve && s.samples < 2)
        throw BadInput("--resolve " + s.resolve +
                       ": a shader resolve reads the samples of a multisampled target, and "
                       "--samples 1 asks for none (ask 2 or more, or use --resolve blit)");
    if (shader_resolve && s.passes > 1)
        throw BadInput("--passes " + std::to_string(s.passes) + " with --resolve " + s.resolve +
                       ": accumulated passes are resolved by blit (use --resolve blit)");
    if (c.any() && s.samples < 2)
        throw BadInput("--sample-mask, --sample-coverage and --alpha-to-coverage act on the "
                       "samples of a multisampled target: --samples 1 asks for none");
    if (c.sample_mask && shader_resolve)
        throw BadInput("--sample-mask with --resolve " + s.resolve +
                       ": the masked prediction is made for the blit (use --resolve blit)");
    if (!c.predictable() && check)
        throw BadInput("--check with --sample-coverage or --alpha-to-coverage: which "
                       "samples the driver covers is its own choice, so nothing predicts it");
    if (f.grating_period && (shader_resolve || s.passes > 1 || c.any()))
        throw BadInput("--grating: the interior-aliasing study is drawn once and resolved by "
                       "blit (no --resolve filter, --passes or coverage controls)");
    if (f.shader_mask && !f.sprite)
        throw BadInput("--shader-sample-mask: the mask is written by the sprite's shader "
                       "(add --sprite)");
    if (f.sprite && (f.grating_period || shader_resolve || s.passes > 1))
        throw BadInput("--sprite: the coverage demo is drawn once and resolved by blit (no "
                       "--grating, --resolve filter or --passes)");
    if ((f.shader_mask && c.any()) || (f.sprite && c.sample_mask))
        throw BadInput("--shader-sample-mask with --sample-mask, --sample-coverage or "
                       "--alpha-to-coverage: one coverage control at a time");
    if (f.shader_mask && s.samples < 2)
        throw BadInput("--shader-sample-mask acts on the samples of a multisampled target: "
                       "--samples 1 asks for none");
}

// GL memory per output pixel (estimated from the formats, not measured): N samples of RGBA8
// colour and depth24/stencil8 (8 B each) over the apron'd target, and the resolve's target:
// RGBA8 for the blit, RGBA32F for the shader (16 B); with --passes, the accumulator's float
// FBO path besides (accum_jitter's 124 B).
inline FrameNeeds frame_needs(const Scene& scene, const Settings& s, const Filter& filter) {
    const int apron = filter.apron_px();
    const int target_w = scene.width + 2 * apron, target_h = scene.height + 2 * apron;
    const double apron_share = double(target_w) * target_h / (double(scene.width) * scene.height);
    const bool shader_resolve = s.resolve != "blit";
    const bool floats = shader_resolve || s.passes > 1;
    return {target_w, target_h,
            8.0 * s.samples * apron_share + (shader_resolve ? 16.0 : 4.0) +
                (s.passes > 1 ? 124.0 : 0.0),
            floats ? scene.width : 0, floats ? scene.height : 0};
}

// ---- The surfaces ---------------------------------------------------------------------------

// What --grating and --sprite draw over the whole target instead of the scene. The grating
// runs at 30 degrees so that neither axis lines up with it; the sprite of the coverage demos
// is centred, alpha 1/2 at 0.3 of the smaller side, its soft band 0.3 of it wide, so alpha
// ramps over tens of pixels.
struct Surfaces {
    ref::Grating grating;
    gl::Sprite sprite;
    std::optional<gl::GratingSurface> grating_surface;
    std::optional<gl::SpriteSurface> sprite_surface;

    Surfaces(gl::Context& ctx, const Scene& scene, const Flags& f)
        : grating(ref::Grating::stripes(f.grating_period.value_or(1.0), 30.0)),
          sprite{{scene.width / 2.0, scene.height / 2.0},
                 0.3 * std::min(scene.width, scene.height),
                 0.3 * std::min(scene.width, scene.height)} {
        if (f.grating_period) grating_surface.emplace(ctx, grating);
        if (f.sprite) sprite_surface.emplace(ctx, sprite, f.shader_mask);
    }
    // Settings::surface for the technique (empty: the scene). The Surfaces outlive it.
    std::function<void(int, int)> draw() {
        if (grating_surface) return [this](int w, int h) { grating_surface->draw(w, h); };
        if (sprite_surface) return [this](int w, int h) { sprite_surface->draw(w, h); };
        return {};
    }
};

// ---- The settings reported ------------------------------------------------------------------

template <class Vec> nlohmann::json points_json(const std::vector<Vec>& points) {
    nlohmann::json a = nlohmann::json::array();
    for (const Vec& p : points)
        a.push_back({p.x, p.y});
    return a;
}

// --json's "settings": what was asked, what the driver granted, and each flag that is not at
// its default. A single-sampled target reports its one position, the pixel centre.
inline nlohmann::json settings_json(const Flags& f, const Technique& t, const PassOffsets& jitter,
                                    int granted) {
    const Settings& s = f.settings;
    const std::vector<glm::vec2>& positions = t.sample_positions();
    nlohmann::json j = {{"samples_asked", s.samples},
                        {"samples_granted", granted},
                        {"sample_positions", positions.empty() ? nlohmann::json::array({{0.5, 0.5}})
                                                               : points_json(positions)},
                        {"resolve", s.resolve},
                        {"filter", t.filter().name()}};
    if (s.passes > 1) {
        j["passes"] = s.passes;
        j["accum"] = gl::to_string(t.accum_path());
        j["pass_offsets"] = points_json(jitter.offsets);
        j["effective_positions"] = points_json(jitter.positions);
        j["pattern_edge_rms"] = jitter.edge.rms;
    }
    const CoverageControls& c = s.controls;
    if (c.sample_mask) j["sample_mask"] = *c.sample_mask;
    if (c.sample_coverage) j["sample_coverage"] = *c.sample_coverage;
    if (c.alpha_to_coverage) j["alpha_to_coverage"] = true;
    if (s.smooth_flags != "off") j["smooth_flags"] = s.smooth_flags;
    if (s.sample_shading) j["sample_shading"] = true;
    if (f.grating_period) j["grating_period"] = *f.grating_period;
    if (f.sprite) j["sprite"] = true;
    if (f.shader_mask) j["shader_sample_mask"] = *f.shader_mask;
    return j;
}

// ---- The scene's prediction -----------------------------------------------------------------

// The samples the resolve sums, as the reference's emulation takes them: every sample of the
// pixel and of its neighbours within the filter's reach, at the driver's positions, weighted by
// the filter at its offset from the pixel centre and normalised (the positions are the same in
// every pixel, so the weights are too). A single-sampled target samples the pixel centre.
inline std::vector<ref::Sample> resolve_samples(const std::vector<glm::vec2>& positions,
                                                const Filter& filter) {
    if (positions.empty()) return {ref::Sample{{0.5, 0.5}, 1.0, 0.0}};
    const int reach = filter.apron_px();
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

// The samples the emulation takes: the resolve's, or with --passes the K passes' K N
// positions (each pass resolved by blit, accumulated with weight 1/K).
inline std::vector<ref::Sample> emulated_samples(const Technique& t, int passes,
                                                 const PassOffsets& jitter) {
    if (passes <= 1) return resolve_samples(t.sample_positions(), t.filter());
    std::vector<ref::Sample> samples;
    for (const glm::dvec2& q : jitter.positions)
        samples.push_back({q, 1.0 / double(jitter.positions.size()), 0.0});
    return samples;
}

// The clear colour as the RGBA8 samples store it.
inline glm::dvec4 stored_rgba8(glm::dvec4 c) {
    for (int k = 0; k < 4; ++k)
        c[k] = quantize8(float(c[k]));
    return c;
}

// What the sample mask does to the prediction: sample s of every pass (index s of the driver's
// positions; the blit's samples are pass-major, N to a pass) is written only when bit s is set,
// and a sample not written keeps the clear colour.
inline Image masked_prediction(const Scene& scene, const std::vector<ref::Sample>& samples, int n,
                               unsigned mask, const ref::EmulateOptions& options) {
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
    const glm::dvec4 bg =
        options.pass_quantization_bits == 8 ? stored_rgba8(scene.background) : scene.background;
    for (std::size_t i = 0; i < image.rgba.size(); ++i)
        image.rgba[i] += float(kept_background * bg[int(i % 4)]);
    return image;
}

// The scene: the filter's ideal image, and the emulation at the driver's positions where the
// coverage controls leave the samples predictable. Tolerance and fraction: the suite's
// defaults (Outcome: 2/255 on 99% of the pixels), one 8-bit step for the samples' storage and
// one for the resolve's rounding.
inline void judge_scene(const SampleApp& app, gl::Context& ctx, const Scene& scene,
                        const Technique& t, const Settings& s, const PassOffsets& jitter,
                        int granted, Outcome& out) {
    app.set_reference(out, scene, t.filter());
    const std::vector<ref::Sample> emulated = emulated_samples(t, s.passes, jitter);
    auto eo = app.emulation(ctx, gl::DrawTarget::Fbo, ref::Geometry::Fixed);
    if (eo && s.controls.sample_mask)
        out.prediction = masked_prediction(scene, emulated, granted, *s.controls.sample_mask, *eo);
    else if (eo && s.controls.predictable())
        out.prediction = ref::render_emulated(scene, emulated, *eo);
}

// ---- The surfaces' references ---------------------------------------------------------------

// A surface covers the whole window: no edges, its reference is judged everywhere.
inline void set_surface_reference(Outcome& out, Image reference, const char* kind) {
    out.edge_mask.assign(std::size_t(reference.width) * reference.height, 0);
    out.reference = std::move(reference);
    out.reference_kind = kind;
}

// The grating: its exact average over each pixel, and shading at the pixel centre or, with
// --sample-shading, at every sample.
inline void judge_grating(const Scene& scene, const ref::Grating& grating,
                          const std::vector<glm::vec2>& positions, bool sample_shading,
                          Outcome& out) {
    set_surface_reference(out, ref::render_grating(grating, scene.width, scene.height),
                          "exact-grating");
    std::vector<glm::dvec2> shaded_at{{0.5, 0.5}};
    if (sample_shading && !positions.empty()) shaded_at.assign(positions.begin(), positions.end());
    out.prediction =
        ref::render_grating_sampled(grating, scene.width, scene.height, shaded_at, true);
}

// The sprite's ideal: blended OVER the background with its alpha (what blending, which
// alpha-to-coverage stands in for, would show), the alpha channel as OVER leaves it.
inline Image sprite_over(const Scene& scene, const gl::Sprite& sprite) {
    const glm::dvec4 bg = scene.background;
    Image im(scene.width, scene.height);
    for (int j = 0; j < scene.height; ++j)
        for (int i = 0; i < scene.width; ++i) {
            const double a = sprite.alpha({i + 0.5, j + 0.5});
            const glm::dvec3 over = a + (1 - a) * glm::dvec3(bg);
            im.set(i, j, glm::vec4(glm::dvec4(over, a * a + (1 - a) * bg.a)));
        }
    return im;
}

// The sprite's prediction: `written` of the N samples written, each white with the sprite's
// alpha at the pixel centre in RGBA8, the others keeping the clear colour.
inline Image sprite_prediction(const Scene& scene, const gl::Sprite& sprite, int written,
                               int granted) {
    const glm::dvec4 q = stored_rgba8(scene.background);
    const double w = double(written) / granted;
    Image im(scene.width, scene.height);
    for (int j = 0; j < scene.height; ++j)
        for (int i = 0; i < scene.width; ++i) {
            const double aq = quantize8(float(sprite.alpha({i + 0.5, j + 0.5})));
            im.set(i, j, glm::vec4(w * glm::dvec4(1, 1, 1, aq) + (1 - w) * q));
        }
    return im;
}

// The sprite: predicted where the samples written are known, i.e. all of them or the shader
// mask's (not under --sample-coverage or --alpha-to-coverage).
inline void judge_sprite(const Scene& scene, const gl::Sprite& sprite, const Flags& f, int granted,
                         Outcome& out) {
    set_surface_reference(out, sprite_over(scene, sprite), "sprite-over");
    if (!f.settings.controls.predictable()) return;
    int written = granted;
    if (f.shader_mask) {
        written = 0;
        for (int k = 0; k < granted; ++k)
            written += (*f.shader_mask >> k) & 1;
    }
    out.prediction = sprite_prediction(scene, sprite, written, granted);
}

// ---- The run --------------------------------------------------------------------------------

inline int run(SampleApp& app, const Flags& flags) {
    const Scene scene = app.scene([] { return builtin_scene("perspective"); });
    Settings s = flags.settings;
    const Filter filter = resolve_filter(s.resolve);
    refuse_bad_combinations(flags, app.options().check);
    auto ctx = app.context(scene, frame_needs(scene, s, filter));
    Surfaces surfaces(*ctx, scene, flags);
    s.surface = surfaces.draw();
    PassOffsets jitter; // the --passes search's result, kept for the emulation and --json
    s.pass_offsets = [&](const std::vector<glm::vec2>& driver, int k) {
        jitter = multisample::pass_offsets(driver, k);
        return jitter.offsets;
    };
    Technique technique(*ctx, scene, s);
    const int granted = std::max<int>(1, int(technique.sample_positions().size()));

    Outcome out;
    out.technique = "multisample";
    out.settings = settings_json(flags, technique, jitter, granted);
    out.samples_per_pixel = granted * s.passes;
    out.frame_ms = app.time_frames([&] { out.image = technique.frame(); });

    if (flags.grating_period)
        judge_grating(scene, surfaces.grating, technique.sample_positions(), s.sample_shading, out);
    else if (flags.sprite)
        judge_sprite(scene, surfaces.sprite, flags, granted, out);
    else
        judge_scene(app, *ctx, scene, technique, s, jitter, granted, out);
    return app.finish(out, scene, *ctx);
}

} // namespace aa::multisample::program
