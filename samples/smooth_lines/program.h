// What smooth_lines and smooth_lines_study share: the technique's flags, the layouts, the set-up
// of a run and its judgement against render_composited (reference/composite.h): each
// primitive's own exact coverage blended the same way, i.e. what a perfect smoothing GL
// computes; also against the beam model and the visible-area image render_exact, whose
// difference at crossings is the method's approximation.
#pragma once

#include "app/sample_app.h"
#include "core/errors.h"
#include "core/json_text.h"
#include "reference/composite.h"
#include "reference/reference.h"
#include "smooth_lines/sample_scenes.h"
#include "smooth_lines/technique.h"
#include "smooth_lines/window_strokes.h"

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace aa::smooth_lines {

// --check: the edge RMSE against render_composited may be at most this on the driver path.
// Measured on llvmpipe (Mesa 22.3.6, osmesa and egl alike, every hint, over and add, in both
// orders): 0.0150 on the `lines` layout, 0.0190 on `fan`, 0.0089 on `crossings`; the bound
// leaves a third more. --depth-mask on measures 0.14-0.23 and fails, as it should.
constexpr double kDriverEdgeRmseBound = 0.025;
// The shader path computes the exact area; what is left is RGBA8 rounding of each blend (half
// a step per channel and primitive) and float positions: the required 2/255.
constexpr double kShaderEdgeRmseBound = 2.0 / 255.0;
// --check: a pixel the reference covers fully (the opaque triangles, a line's inside) may be off
// by one 8-bit step: the composite's base is the triangles rounded to RGBA8 half up, while
// llvmpipe rounds a colour whose 255c is a float tie to even (0.3: 76.5 -> 76, measured); dEQP
// allows the same +-1 on fully covered pixels. A triangle drawn wrong fails here even where
// there are no line edges to judge.
constexpr double kInteriorMaxAbsBound = 1.01 / 255.0;
// The driver path: llvmpipe's smooth lines ramp their alpha over a pixel inside the line too
// (draw_pipe_aaline.c), so pixels well inside a wide line differ by a few steps: measured 0.0118
// (`lines`), 0.0157 (`fan`); bound about 2x. A triangle drawn wrong still errs by far more.
constexpr double kDriverInteriorMaxAbsBound = 0.03;

struct Flags {
    Settings settings;
    std::string depth_mask = "off", layout = "grid";
};

inline void add_flags(CLI::App& cli, Flags& f) {
    cli.add_option("--hint", f.settings.hint, "GL_LINE_SMOOTH_HINT and GL_POINT_SMOOTH_HINT")
        ->capture_default_str()
        ->check(CLI::IsMember({"fastest", "nicest", "dont_care"}));
    cli.add_option("--blend", f.settings.blend,
                   "over: GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA (area model); add: GL_SRC_ALPHA, "
                   "GL_ONE (stroke display)")
        ->capture_default_str()
        ->check(CLI::IsMember({"over", "add"}));
    cli.add_flag("--reverse", f.settings.reverse, "draw the lines and points in reverse order");
    cli.add_option("--depth-mask", f.depth_mask,
                   "depth writes while drawing the lines (depth test on): off as the book says, "
                   "on to see the bad crossings")
        ->capture_default_str()
        ->check(CLI::IsMember({"on", "off"}));
    cli.add_option("--coverage", f.settings.coverage,
                   "driver: GL's smoothing; shader: the exact-coverage shader "
                   "(gl/coverage_shader.h); auto: driver where the caps probe measures smooth "
                   "coverage for the scene's lines and points and their sizes are in range, "
                   "else shader")
        ->capture_default_str()
        ->check(CLI::IsMember({"driver", "shader", "auto"}));
    cli.add_option("--layout", f.layout,
                   "the default scene: grid (widths 0.5-8 x angles 0-90, points), lines (the "
                   "grid's lines of 1-8 px), fan (120 lines from one point), crossings (depth "
                   "test, opaque squares), roping (long slanted lines); the files "
                   "samples/smooth_lines/scenes/<layout>.json")
        ->capture_default_str()
        ->check(CLI::IsMember({"grid", "lines", "fan", "crossings", "roping"}));
    cli.footer("Without --scene or --builtin: the --layout scene (grid).");
}

// The --layout scene: its file, compiled into the program.
inline Scene layout_scene(const std::string& name) {
    return parse_scene(std::string(scenes::text(name)),
                       "samples/smooth_lines/scenes/" + name + ".json");
}

// RMSE over the pixels of `mask` (all four channels), 0 for an empty mask.
inline double masked_rmse(const Image& a, const Image& b, const std::vector<std::uint8_t>& mask) {
    double sum = 0;
    std::size_t n = 0;
    for (int j = 0; j < a.height; ++j)
        for (int i = 0; i < a.width; ++i) {
            if (!mask[std::size_t(j) * a.width + i]) continue;
            const glm::vec4 d = a.at(i, j) - b.at(i, j);
            sum += double(glm::dot(d, d));
            n += 4;
        }
    return n ? std::sqrt(sum / double(n)) : 0.0;
}

// The image with alpha 0 everywhere: for comparing colours only.
inline Image rgb_only(Image im) {
    for (std::size_t k = 3; k < im.rgba.size(); k += 4)
        im.rgba[k] = 0;
    return im;
}

// One run: the scene, its context, the technique set up, and what is judged.
struct Run {
    Scene scene, triangles;
    std::unique_ptr<gl::Context> ctx;
    ref::WindowScene ws;
    std::unique_ptr<Technique> technique;
    std::string blocker; // why the driver path cannot be judged ("" when it can or unused)
    Outcome out;
    Image base, beam; // the emulated triangles the composite blends onto; the beam model
    ref::CompositeResult area;
    ref::ExactResult exact;
    Judgement jd;
    nlohmann::json j;
    double bound = 0, interior_bound = 0;
    bool pass = false;
};

inline std::unique_ptr<Run> start(SampleApp& app, Flags f) {
    auto r = std::make_unique<Run>();
    f.settings.depth_mask = f.depth_mask == "on";
    r->scene = app.scene([&] { return layout_scene(f.layout); });
    const std::string origin =
        app.options().scene_file.empty() ? r->scene.name : app.options().scene_file;
    // GL memory per pixel: the RGBA8 target with depth24/stencil8 (8 B) and its float
    // read-back (16 B), estimated from the formats.
    r->ctx = app.context(r->scene, {r->scene.width, r->scene.height, 24.0, 0, 0});
    r->ws = ref::to_window(r->scene, {0, 0}, 0, app.options().threads);
    r->technique =
        std::make_unique<Technique>(*r->ctx, r->scene, f.settings, window_strokes(r->scene, r->ws));
    const Technique& t = *r->technique;
    r->blocker = t.uses_shader() ? "" : t.driver_blocker();
    if (!t.uses_shader() && t.ranges().clamped)
        std::fprintf(
            stderr, "%s: warning: %s: %d sizes clamped into the driver's range (first: %s)\n",
            app.name().c_str(), origin.c_str(), t.ranges().clamped, t.ranges().first.c_str());
    if (app.options().check && !r->blocker.empty()) throw Unavailable(r->blocker);
    r->triangles = r->scene;
    std::erase_if(r->triangles.primitives,
                  [](const Primitive& p) { return p.type != PrimitiveType::Triangle; });
    Outcome& out = r->out;
    out.technique = "smooth_lines";
    out.settings = {{"hint", f.settings.hint},
                    {"blend", f.settings.blend},
                    {"reverse", f.settings.reverse},
                    {"depth_mask", f.depth_mask},
                    {"coverage", f.settings.coverage},
                    {"coverage_used", t.uses_shader() ? "shader" : "driver"}};
    if (app.options().scene_file.empty() && app.options().builtin.empty())
        out.settings["layout"] = f.layout;
    return r;
}

// The references and the judgement of r.out.image, the JSON line's "smooth" and "check".
// `as_stored` maps a linear reference to what the framebuffer stores (sRGB-encoded or not).
template <class Stored> void judge(SampleApp& app, Run& r, Stored as_stored) {
    const Technique& t = *r.technique;
    const ref::Blend mode = t.settings().blend == "add" ? ref::Blend::Add : ref::Blend::Over;
    // The prediction: each primitive's exact own coverage as alpha, blended the same way onto
    // the GL's own triangles (emulated), and the two other models for comparison.
    r.base = app.predicted_aliased(*r.ctx, r.triangles);
    ref::CompositeOptions co{.reverse = t.settings().reverse,
                             .opaque_triangles = true,
                             .base = &r.base,
                             .threads = app.options().threads};
    r.area = ref::render_composited(r.scene, mode, co);
    co.model = ref::LineModel::Beam;
    r.beam = as_stored(ref::render_composited(r.scene, mode, co).image);
    r.exact = ref::render_exact(r.scene, {.threads = app.options().threads});
    r.exact.image = as_stored(r.exact.image);
    r.out.reference = as_stored(r.area.image);
    r.out.edge_mask = r.area.edge_mask;
    r.out.reference_kind = std::string("composited-area-") + ref::blend_name(mode);
    r.jd = app.judge(r.out);
    r.j = app.result_json(r.out, r.jd, r.scene, *r.ctx);
    const Comparison vs_beam = compare_images(r.out.image, r.beam, &r.area.edge_mask);
    // The visible-area image's alpha is the scene's (1 here); GL's alpha channel blends
    // a x a + (1 - a) x dst like the composite: compare colours only.
    const Comparison vs_exact =
        compare_images(rgb_only(r.out.image), rgb_only(r.exact.image), &r.exact.edge_mask);
    const Comparison model_gap =
        compare_images(rgb_only(r.out.reference), rgb_only(r.exact.image), &r.area.overlap_mask);
    std::size_t overlaps = 0;
    for (auto m : r.area.overlap_mask)
        overlaps += m;
    r.j["smooth"] = {
        {"driver_line_smooth_fractional", t.caps().line_smooth.fractional()},
        {"driver_point_smooth_fractional", t.caps().point_smooth.fractional()},
        {"smooth_line_width_range", {t.ranges().lines[0], t.ranges().lines[1]}},
        {"smooth_point_size_range", {t.ranges().points[0], t.ranges().points[1]}},
        {"sizes_clamped", t.ranges().clamped},
        {"edge_rmse_vs_beam", vs_beam.edge.rmse},
        {"edge_rmse_vs_exact", vs_exact.edge.rmse},
        {"crossing_pixels", overlaps},
        {"crossing_rmse", masked_rmse(r.out.image, r.area.image, r.area.overlap_mask)},
        {"composited_vs_exact_at_crossings", model_gap.edge.rmse},
    };
    r.bound = t.uses_shader() ? kShaderEdgeRmseBound : kDriverEdgeRmseBound;
    r.interior_bound = t.uses_shader() ? kInteriorMaxAbsBound : kDriverInteriorMaxAbsBound;
    r.pass =
        r.jd.reference.edge.rmse <= r.bound && r.jd.reference.interior.max_abs <= r.interior_bound;
    r.j["check"] = {{"edge_rmse", r.jd.reference.edge.rmse},
                    {"bound", r.bound},
                    {"interior_max_abs", r.jd.reference.interior.max_abs},
                    {"interior_bound", r.interior_bound},
                    {"pass", r.blocker.empty() && r.pass}};
    if (!r.blocker.empty()) r.j["check"]["unavailable"] = r.blocker;
}

// The JSON line or the text lines, then the exit status (--check: the bounds above).
inline int finish(SampleApp& app, Run& r) {
    if (app.options().json) {
        std::printf("%s\n", json_text(r.j).c_str());
    } else {
        app.print_result(r.out, r.jd, r.scene, *r.ctx);
        std::printf(
            "  coverage %s; edge rmse vs beam model %.5f, vs visible area %.5f; at "
            "%zu crossing pixels %.5f\n",
            r.technique->uses_shader() ? "shader" : "driver",
            double(r.j["smooth"]["edge_rmse_vs_beam"]), double(r.j["smooth"]["edge_rmse_vs_exact"]),
            std::size_t(r.j["smooth"]["crossing_pixels"]), double(r.j["smooth"]["crossing_rmse"]));
    }
    if (!app.options().check || r.pass) return kExitOk;
    if (r.jd.reference.edge.rmse > r.bound)
        std::fprintf(stderr, "%s: edge rmse %.5f against render_composited exceeds %.4f\n",
                     app.name().c_str(), r.jd.reference.edge.rmse, r.bound);
    else
        std::fprintf(stderr,
                     "%s: a fully covered pixel is off by %.5f against render_composited, "
                     "more than %.5f\n",
                     app.name().c_str(), r.jd.reference.interior.max_abs, r.interior_bound);
    return kExitFailure;
}

} // namespace aa::smooth_lines
