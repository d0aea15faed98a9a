// The texture_brush program around the technique, shared by texture_brush (main.cpp) and
// texture_brush_study (study.cpp): the flags mapped to Settings, the --layout scenes, the
// judging against render_composited (reference/composite.h: each primitive's own exact
// coverage as alpha, blended the same way, what a perfect smoothing GL computes, as for
// smooth_lines; for the square, star and ring brushes the exact coverage of that shape), each
// stroke's summed coverage, and the --json result. The technique itself is technique.cpp.
#pragma once

#include "app/sample_app.h"
#include "core/errors.h"
#include "core/json_text.h"
#include "core/parallel.h"
#include "gl/caps.h"
#include "image/compare.h"
#include "reference/brush.h"
#include "reference/composite.h"
#include "reference/reference.h"
#include "scene/build.h"
#include "texture_brush/sample_scenes.h"
#include "texture_brush/technique.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

namespace aa::texture_brush::program {

// ---- Bounds ---------------------------------------------------------------------------------

// --check: where the brush matches the primitives (sizes from T/4 to T/2 pixels: the matched
// size T/2, or minified at most 2x), the edge RMSE against the composite of exact coverage is
// at most this. The texture's texel grid is not the pixel grid: interpolating a box-filtered
// image between texels is a box convolved with a tent, worst when a pixel centre falls on a
// texel corner. Measured on llvmpipe (osmesa and egl): the sizes layout, T = 4..128, linear and
// trilinear with mipmaps, at most 0.049; one point centred on a pixel centre (the worst offset)
// 0.112-0.131 for 4-32 px, lines at most 0.009. The bound is the worst with a third more.
// Nearest filtering measures 0.19-0.26 and fails.
constexpr double kEdgeRmseBound = 0.175;
// ... and each primitive drawn alone sums to its exact area within 3% (measured at most 2.9%,
// linear at T = 8, and 1.1% trilinear).
constexpr double kSumTolerance = 0.03;
// ... and away from the edges (kInteriorMarginPx from every pixel the reference sees partly
// covered, or where its colour changes) every channel is within kInteriorBound of it. The
// margin: linear reconstruction blurs the brush's rim half a texel inwards, into the pixels
// beside an edge (measured there up to 0.16). The bound: two 8-bit steps (the GL_ALPHA8 brush's
// rounding, and the driver's filtering of it) and half a step of the RGBA8 output. Measured on
// scenes/strokes.json at 16 texels: llvmpipe 1/255, softpipe 2/255 (osmesa and egl alike); on
// the sizes layout, T = 4..256, 0.
constexpr double kInteriorBound = 2.5 / 255;
constexpr int kInteriorMarginPx = 1;

// The largest brush: each level is filtered as an RGBA float image of n x n texels (16 B a
// texel, 268 MB at 4096), and the study ends at 256.
constexpr int kMaxBrushSize = 4096;
// The sizes layout's window is 16 S + 24 by 8 S + 12 px for size S: 128 px is a 2072 x 1036
// window (a few seconds of exact reference); 512 px would be 8216 x 4108 (39 s, 3.8 GB
// measured), which no one asks for by accident.
constexpr double kMaxSizesLayoutSize = 128;

// ---- Flags ----------------------------------------------------------------------------------

struct Flags {
    std::string brush = "disc", filter = "trilinear", blend = "over", pipeline = "shader",
                layout = "grid", mipmaps = "on";
    int brush_size = 64, supersample = 1;
    double screen_size = 0;
    bool reverse = false;
};

inline void add_flags(CLI::App& cli, Flags& f) {
    cli.add_option("--brush-size", f.brush_size,
                   "brush texture size in texels (level 0 is T x T; a power of two with "
                   "mipmaps); the shape fills its inner half, so it matches points and lines of "
                   "T/2 px")
        ->capture_default_str();
    cli.add_option("--supersample", f.supersample,
                   "texels per pixel the brush is filtered for: 1, each texel the exact area of "
                   "the shape in it; 2, the shape filtered with a box of 2 x 2 texels (one "
                   "pixel) and drawn with a level-of-detail bias of -1, so the brush matches "
                   "at T/4 px")
        ->capture_default_str()
        ->check(CLI::IsMember({1, 2}));
    cli.add_option("--brush", f.brush,
                   "the brush: disc (box-filtered disc), gaussian (Gaussian-filtered), square, "
                   "star, ring (points; lines take the disc's box filter)")
        ->capture_default_str()
        ->check(CLI::IsMember({"disc", "gaussian", "square", "star", "ring"}));
    cli.add_option("--texture-filter", f.filter,
                   "the reconstruction: nearest, linear, trilinear (GL_LINEAR_MIPMAP_LINEAR)")
        ->capture_default_str()
        ->check(CLI::IsMember({"nearest", "linear", "trilinear"}));
    cli.add_option("--mipmaps", f.mipmaps,
                   "on: every level, filtered from the shape (nearest and linear then pick the "
                   "nearest level); off: level 0 alone (not with trilinear)")
        ->capture_default_str()
        ->check(CLI::IsMember({"on", "off"}));
    cli.add_option("--blend", f.blend,
                   "over: GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA; add: GL_SRC_ALPHA, GL_ONE")
        ->capture_default_str()
        ->check(CLI::IsMember({"over", "add"}));
    cli.add_option("--pipeline", f.pipeline,
                   "fixed: glTexEnv(GL_MODULATE) and client arrays (the book's way); shader: "
                   "the equivalent GLSL program")
        ->capture_default_str()
        ->check(CLI::IsMember({"fixed", "shader"}));
    cli.add_option("--layout", f.layout,
                   "the default scene: grid (lines 1-8 px at 0-90 degrees with each cap kind, "
                   "points 1-32 px), sizes (points and lines of --screen-size px), shapes "
                   "(points 6-48 px over a triangle); with --check and no --layout: sizes, "
                   "the sizes the check holds for")
        ->capture_default_str()
        ->check(CLI::IsMember({"grid", "sizes", "shapes"}));
    cli.add_option("--screen-size", f.screen_size,
                   "the sizes layout's point size and line width in pixels (default: the "
                   "brush's matched size, --brush-size / 2), at most " +
                       std::to_string(int(kMaxSizesLayoutSize)) + " px")
        ->check(CLI::Range(0.25, kMaxSizesLayoutSize));
    cli.add_flag("--reverse", f.reverse, "draw the lines and points in reverse order");
    cli.footer("Without --scene or --builtin: the --layout scene (grid).");
}

// The flags as Settings, refusing the combinations the technique cannot draw.
inline Settings settings_of(const Flags& f, int threads) {
    Settings s;
    ref::brush_from_name(f.brush, s.brush);
    s.brush_size = f.brush_size;
    s.supersample = f.supersample;
    s.mipmaps = f.mipmaps == "on";
    s.filter = f.filter == "nearest"  ? gl::BrushFilter::Nearest
               : f.filter == "linear" ? gl::BrushFilter::Linear
                                      : gl::BrushFilter::Trilinear;
    s.blend = f.blend == "add" ? Blend::Add : Blend::Over;
    s.pipeline = f.pipeline == "fixed" ? gl::BrushPipeline::Fixed : gl::BrushPipeline::Shader;
    s.reverse = f.reverse;
    s.threads = threads;
    if (s.filter == gl::BrushFilter::Trilinear && !s.mipmaps)
        throw BadInput("--texture-filter trilinear with --mipmaps off: trilinear filtering "
                       "blends two mipmap levels");
    if (s.brush_size < 2 || s.brush_size > kMaxBrushSize)
        throw BadInput("--brush-size " + std::to_string(s.brush_size) + ": 2 to " +
                       std::to_string(kMaxBrushSize) +
                       " texels (the brush is made on the CPU, 16 bytes a texel while it is "
                       "filtered)");
    if (s.mipmaps && (s.brush_size & (s.brush_size - 1)))
        throw BadInput("--brush-size " + std::to_string(s.brush_size) +
                       ": not a power of two, which mipmaps need (each level half the last; "
                       "or --mipmaps off)");
    return s;
}

// ---- Layouts --------------------------------------------------------------------------------

// sizes: every point and line `size` pixels (the disparity study's and the coverage checks'
// scene): four points at sub-pixel offsets and four lines at 0, 30, 45 and 80 degrees, 3 x size
// long (butt ends: each line's area is exactly width x length). Generated, not a scene file:
// it is a family of scenes, one for each --screen-size.
inline Scene sizes_layout(double size) {
    const glm::dvec4 white{1, 1, 1, 1};
    const double cell = std::max(8.0, std::ceil(4 * size + 6));
    Scene s = build::pixel_scene("brush_sizes", int(4 * cell), int(2 * cell), {0.1, 0.1, 0.1, 1});
    const double offsets[][2] = {{0.0, 0.0}, {0.25, 0.5}, {0.5, 0.125}, {0.37, 0.81}};
    const double degrees[] = {0, 30, 45, 80};
    for (int k = 0; k < 4; ++k) {
        const glm::dvec2 c(std::floor((k + 0.5) * cell) + offsets[k][0],
                           std::floor(0.5 * cell) + offsets[k][1]);
        s.primitives.push_back(build::point({c, 0}, size, white));
    }
    for (int k = 0; k < 4; ++k) {
        const glm::dvec2 c((k + 0.5) * cell + 0.13, 1.5 * cell + 0.31);
        const double t = degrees[k] * std::numbers::pi / 180;
        const glm::dvec2 d = 1.5 * size * glm::dvec2(std::cos(t), std::sin(t));
        s.primitives.push_back(build::line({c - d, 0}, {c + d, 0}, size, white, LineCap::Butt));
    }
    return s;
}

// --layout NAME: grid and shapes are the scene files scenes/NAME.json (compiled in).
inline Scene layout_scene(const std::string& name, double sizes_px) {
    if (name == "sizes") return sizes_layout(sizes_px);
    return parse_scene(std::string(scenes::text(name)),
                       "samples/texture_brush/scenes/" + name + ".json");
}

// ---- Judging --------------------------------------------------------------------------------

// The exact coverage of each stroke's shape, in draw order (composite.h's footprints; points
// of a square, star or ring brush get that shape's exact coverage instead of the disc's, and
// the disc's is not computed for them).
inline std::vector<ref::Footprint> shaped_footprints(const Scene& scene,
                                                     const ref::WindowScene& ws,
                                                     ref::BrushShape shape, int threads) {
    const ref::CompositeOptions own{.opaque_triangles = true, .threads = threads};
    if (shape == ref::BrushShape::Disc || shape == ref::BrushShape::Gaussian)
        return ref::footprints(ws, scene, own);
    if (scene.depth_test)
        throw BadInput("--brush " + std::string(ref::brush_name(shape)) +
                       " with a depth-tested scene: the reference models that brush's points "
                       "without occlusion (use disc or gaussian)");
    auto is_point = [&](const ref::WindowPrimitive& w) {
        return scene.primitives[w.source].type == PrimitiveType::Point;
    };
    // The lines (and triangles) through the exact engine, the points by their shape.
    ref::WindowScene lines = ws;
    std::erase_if(lines.primitives, is_point);
    std::vector<ref::Footprint> line_prints = ref::footprints(lines, scene, own);
    std::vector<const ref::WindowPrimitive*> points;
    for (const auto& w : ws.primitives)
        if (is_point(w)) points.push_back(&w);
    std::vector<ref::Footprint> point_prints(points.size());
    parallel_for(
        int(points.size()),
        [&](int k) {
            const ref::WindowPrimitive& w = *points[k];
            const ref::ShapeCoverage c = ref::point_shape_coverage(
                shape, w.center, scene.primitives[w.source].size, scene.width, scene.height);
            point_prints[k] = {w.source, c.x0, c.y0, c.w, c.h, c.coverage};
        },
        threads);
    // Merged back into draw order: both lists are in scene order.
    std::vector<ref::Footprint> out;
    out.reserve(line_prints.size() + point_prints.size());
    std::merge(
        std::make_move_iterator(line_prints.begin()), std::make_move_iterator(line_prints.end()),
        std::make_move_iterator(point_prints.begin()), std::make_move_iterator(point_prints.end()),
        std::back_inserter(out),
        [](const ref::Footprint& a, const ref::Footprint& b) { return a.source < b.source; });
    return out;
}

// The sizes --check holds for: from a quarter to half the brush's texels (over the
// supersampling), brushes of 4 texels and more.
inline std::string check_blocker(const Scene& scene, int brush_size, int supersample) {
    double lo = INFINITY, hi = 0;
    for (const Primitive& p : scene.primitives) {
        if (p.type == PrimitiveType::Triangle) continue;
        const double v = p.type == PrimitiveType::Line ? p.width : p.size;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    if (hi == 0) return "--check: the scene has no points or lines";
    // A 2-texel brush cannot hold a filtered edge (measured edge RMSE 0.144 at 1 px).
    if (brush_size < 4) return "--check: a brush of fewer than 4 texels is not checked";
    const double min = 0.25 * brush_size / supersample, max = 0.5 * brush_size / supersample;
    if (lo >= min && hi <= max) return "";
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "--check: sizes %g-%g px lie outside [%g, %g] px, where a brush of %d texels "
                  "is checked (T/4 to T/2 over --supersample: matched, or minified at most 2x)",
                  lo, hi, min, max, brush_size);
    return buf;
}

// The pixels within `n` of an edge of the reference (its mask, or a change of colour), or of
// the window's border: what the interior bound leaves out.
inline std::vector<std::uint8_t> widened_edges(const Image& reference,
                                               const std::vector<std::uint8_t>& edge_mask, int n) {
    const int w = reference.width, h = reference.height;
    std::vector<std::uint8_t> out(edge_mask.size(), 0);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            bool edge = x < n || y < n || x >= w - n || y >= h - n;
            for (int yy = std::max(0, y - n); !edge && yy <= std::min(h - 1, y + n); ++yy)
                for (int xx = std::max(0, x - n); !edge && xx <= std::min(w - 1, x + n); ++xx)
                    edge = edge_mask[std::size_t(yy) * w + xx] ||
                           reference.at(xx, yy) != reference.at(x, y);
            out[std::size_t(y) * w + x] = edge;
        }
    return out;
}

// Each stroke drawn alone (Technique::stroke_alone): its summed coverage against its exact
// area, as --json's per_primitive; returns the worst relative error.
inline double summed_coverage(Technique& technique, const Scene& scene,
                              const std::vector<ref::Footprint>& prints, nlohmann::json& per) {
    double worst = 0;
    per = nlohmann::json::array();
    for (std::size_t k = 0; k < technique.strokes(); ++k) {
        const Image im = technique.stroke_alone(k);
        const std::size_t source = technique.source(k);
        const Primitive& p = scene.primitives[source];
        double gl_sum = 0;
        int partial = 0;
        for (int y = 0; y < im.height; ++y)
            for (int x = 0; x < im.width; ++x) {
                const float a = im.at(x, y).a;
                gl_sum += a;
                partial += a > 0.5f / 255 && a < 1 - 0.5f / 255;
            }
        gl_sum /= p.color.a;
        double ideal = 0;
        for (const ref::Footprint& f : prints)
            if (f.source == source) ideal = f.sum();
        const bool is_line = p.type == PrimitiveType::Line;
        if (ideal > 0) worst = std::max(worst, std::abs(gl_sum / ideal - 1));
        per.push_back({{"index", source},
                       {"type", is_line ? "line" : "point"},
                       {"size", is_line ? p.width : p.size},
                       {"caps", is_line ? cap_name(p.caps) : "none"},
                       {"gl_coverage", gl_sum},
                       {"ideal_area", ideal},
                       {"partial_pixels", partial}});
    }
    return worst;
}

// ---- The run --------------------------------------------------------------------------------

// The body of both programs; `sums`: each stroke's summed coverage also without --check.
inline int run(SampleApp& app, Flags& f, bool sums) {
    const Settings s = settings_of(f, app.options().threads);
    const double matched = matched_size_px(s);
    // --check holds for brushes drawn at their matched size (check_blocker): its own default
    // scene is the one of that size, so that the defaults are a valid --check.
    if (app.options().check && app.cli().count("--layout") == 0) f.layout = "sizes";
    if (app.cli().count("--screen-size") > 0 && f.layout != "sizes")
        throw BadInput("--screen-size sets the sizes layout's size: it needs --layout sizes");
    if (f.layout == "sizes" && !(f.screen_size > 0) && matched > kMaxSizesLayoutSize)
        throw BadInput("--layout sizes at the matched size of --brush-size " +
                       std::to_string(s.brush_size) + " (" + std::to_string(int(matched)) +
                       " px) needs a " + std::to_string(int(16 * matched + 24)) + " x " +
                       std::to_string(int(8 * matched + 12)) + " window: at most " +
                       std::to_string(int(kMaxSizesLayoutSize)) +
                       " px (give --screen-size or a smaller --brush-size)");
    const double sizes_px = f.screen_size > 0 ? f.screen_size : matched;
    const Scene scene = app.scene([&] { return layout_scene(f.layout, sizes_px); });
    if (app.options().check) {
        sums = true; // the check includes each primitive's summed coverage
        if (const std::string why = check_blocker(scene, s.brush_size, s.supersample);
            !why.empty())
            throw BadInput(why);
    }
    // GL memory per pixel: the RGBA8 target with depth24/stencil8 (8 B) and its float
    // read-back (16 B).
    auto ctx = app.context(scene, {scene.width, scene.height, 24.0, 0, 0});
    const gl::Caps caps = gl::probe_caps(*ctx);
    Technique technique(*ctx, scene, s);

    Outcome out;
    out.technique = "texture_brush";
    out.settings = {{"brush", f.brush},        {"brush_size", s.brush_size},
                    {"texture_filter", f.filter}, {"mipmaps", s.mipmaps},
                    {"blend", f.blend},        {"pipeline", f.pipeline},
                    {"reverse", s.reverse},    {"supersample", s.supersample}};
    if (app.options().scene_file.empty() && app.options().builtin.empty()) {
        out.settings["layout"] = f.layout;
        if (f.layout == "sizes") out.settings["screen_size"] = sizes_px;
    }
    out.frame_ms = app.time_frames([&] { out.image = technique.frame(); });

    // The reference: each primitive's exact coverage as alpha, blended the same way onto the
    // GL's own triangles (emulated).
    const ref::Blend mode = s.blend == Blend::Add ? ref::Blend::Add : ref::Blend::Over;
    const Image base = app.predicted_aliased(*ctx, technique.triangles());
    const ref::WindowScene ws = ref::to_window(scene, {0, 0}, 0, app.options().threads);
    const std::vector<ref::Footprint> prints =
        shaped_footprints(scene, ws, s.brush, app.options().threads);
    const ref::CompositeOptions co{.reverse = s.reverse,
                                   .opaque_triangles = true,
                                   .base = &base,
                                   .threads = app.options().threads};
    const ref::CompositeResult area = ref::composite_footprints(scene, prints, mode, co);
    out.reference = area.image;
    out.edge_mask = area.edge_mask;
    out.reference_kind = std::string("composited-area-") + ref::blend_name(mode);
    const Judgement jd = app.judge(out);
    std::optional<Image> aliased;
    if (!app.options().aliased_out.empty()) aliased = app.aliased_image(*ctx, scene);

    nlohmann::json j = app.result_json(out, jd, scene, *ctx);
    j["brush"] = {{"textures", technique.textures()},
                  {"levels", technique.levels()}, // each texture's mipmap levels
                  {"matched_size_px", matched},
                  {"quads", technique.quads()},
                  {"max_texture_size", technique.max_texture_size()},
                  {"driver_point_smooth_fractional", caps.point_smooth.fractional()}};
    double worst_sum = 0;
    if (sums) {
        worst_sum = summed_coverage(technique, scene, prints, j["per_primitive"]);
        j["worst_sum_error"] = worst_sum;
    }
    const std::vector<std::uint8_t> margin =
        widened_edges(area.image, area.edge_mask, kInteriorMarginPx);
    const ErrorStats inside = compare_images(out.image, out.reference, &margin).interior;
    const bool pass = jd.reference.edge.rmse <= kEdgeRmseBound &&
                      (!sums || worst_sum <= kSumTolerance) &&
                      (!app.options().check || inside.max_abs <= kInteriorBound);
    j["check"] = {{"edge_rmse", jd.reference.edge.rmse},
                  {"bound", kEdgeRmseBound},
                  {"sum_tolerance", kSumTolerance},
                  {"interior_max_abs", inside.max_abs},
                  {"interior_max_at", {inside.max_x, inside.max_y}},
                  {"interior_bound", kInteriorBound},
                  {"interior_margin_px", kInteriorMarginPx},
                  {"pass", pass}};
    // Written once every GL step is done: a GL error above leaves no file.
    app.write_outputs(out, aliased);
    if (app.options().json) {
        std::printf("%s\n", json_text(j).c_str());
    } else {
        app.print_result(out, jd, scene, *ctx);
        std::printf("  brush %s %d texels, %s%s, %zu quads%s\n", f.brush.c_str(), s.brush_size,
                    f.filter.c_str(), s.mipmaps ? " mipmapped" : "", technique.quads(),
                    sums ? (", worst summed coverage " +
                            std::to_string(100 * worst_sum).substr(0, 5) + "%")
                               .c_str()
                         : "");
    }
    if (app.options().check && !pass) {
        std::fprintf(stderr,
                     "texture_brush: edge rmse %.5f against render_composited (bound %.4f), "
                     "interior max %.5f at (%d, %d) (bound %.4f)%s\n",
                     jd.reference.edge.rmse, kEdgeRmseBound, inside.max_abs, inside.max_x,
                     inside.max_y, kInteriorBound,
                     sums ? (", worst summed coverage " + std::to_string(worst_sum)).c_str()
                          : "");
        return kExitFailure;
    }
    return kExitOk;
}

// The whole program, built anew on each call (`--batch` runs it many times in one process):
// texture_brush (sums false) and texture_brush_study (sums true, and its --sums flag, which
// it accepts and always has on) differ in nothing else.
inline int main_program(int argc, char** argv, const char* name, const char* about, bool sums) {
    SampleApp app(name, about);
    Flags flags;
    add_flags(app.cli(), flags);
    bool sums_flag = sums;
    if (sums)
        app.cli().add_flag("--sums", sums_flag, "each point and line drawn alone, its summed "
                                                "alpha against its exact area (always on here)");
    return app.run(argc, argv, [&](SampleApp& app) { return run(app, flags, sums); });
}

} // namespace aa::texture_brush::program
