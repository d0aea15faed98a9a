// texture_brush — antialiased points and lines drawn with alpha textures (book section 10.5).
//
// The opaque triangles are drawn first. Then every point is a quad centred on it and every line
// a rectangle of its width centred on and aligned with its segment (with its end caps), each
// textured with an ALPHA brush: a prefiltered image of the shape, made by filtering it
// (reference/brush.h: the exact box-filtered coverage at the texture's resolution, or a
// Gaussian-filtered one), mipmapped. GL_MODULATE multiplies the primitive's colour by the
// texture, and blending puts the result onto what is there: GL_SRC_ALPHA with
// GL_ONE_MINUS_SRC_ALPHA (`over`) or GL_ONE (`add`), depth test on and depth mask off. The
// texture filter is the reconstruction filter: nearest, linear or trilinear, with or without
// mipmaps; it works while the texture's size and the primitive's size on screen are close.
//
// Judged against render_composited (reference/composite.h): each primitive's own exact coverage
// as alpha, blended the same way (what a perfect smoothing GL computes, as for smooth_lines);
// for the square, star and ring brushes the exact coverage of that shape.
#include "app/sample_app.h"
#include "app/tool_main.h"
#include "core/errors.h"
#include "core/json_text.h"
#include "core/parallel.h"
#include "gl/brush_strokes.h"
#include "gl/caps.h"
#include "gl/framebuffer.h"
#include "gl/functions.h"
#include "gl/scene_renderer.h"
#include "image/compare.h"
#include "reference/brush.h"
#include "reference/composite.h"
#include "reference/reference.h"
#include "scene/build.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iterator>
#include <numbers>
#include <string>
#include <vector>

using namespace aa;

namespace {

// ---- Built-in layouts (--layout) ------------------------------------------------------------

const glm::dvec4 kWhite{1, 1, 1, 1}, kBackground{0.1, 0.1, 0.1, 1};

// Scenes in pixel units (scene/build.h), on the layouts' background.
Scene pixel_scene(const std::string& name, int w, int h) {
    return build::pixel_scene(name, w, h, kBackground);
}
Primitive line(glm::dvec2 a, glm::dvec2 b, double width, LineCap caps, glm::dvec4 color = kWhite) {
    return build::line({a, 0}, {b, 0}, width, color, caps);
}
Primitive point(glm::dvec2 c, double size, glm::dvec4 color = kWhite) {
    return build::point({c, 0}, size, color);
}

// grid: lines of widths 1-8 px at 0-90 degrees (15-degree steps), one row group per cap kind,
// and a row of points of 1-32 px; everything off the pixel grid by non-dyadic amounts.
Scene grid_layout() {
    const double widths[] = {1, 2, 4, 8};
    const double sizes[] = {1, 2, 4, 8, 16, 32};
    constexpr int kCell = 40, kAngles = 7;
    constexpr double kLength = 20;
    const int rows = 3 * int(std::size(widths));
    Scene s = pixel_scene("brush_grid", kAngles * kCell, rows * kCell + 48);
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < int(std::size(widths)); ++r)
            for (int k = 0; k < kAngles; ++k) {
                const glm::dvec2 centre((k + 0.5) * kCell + 0.17,
                                        48 + (c * std::size(widths) + r + 0.5) * kCell + 0.29);
                const double t = k * 15 * std::numbers::pi / 180;
                const glm::dvec2 d = 0.5 * kLength * glm::dvec2(std::cos(t), std::sin(t));
                s.primitives.push_back(line(centre - d, centre + d, widths[r], LineCap(c)));
            }
    double x = 4;
    for (double size : sizes) {
        s.primitives.push_back(point({x + 0.5 * size + 0.21, 24.33}, size));
        x += size + 12;
    }
    return s;
}

// sizes: every point and line `size` pixels (the study's and the coverage tests' scene): four
// points at sub-pixel offsets and four lines at 0, 30, 45 and 80 degrees, 3 x size long
// (butt ends: each line's area is exactly width x length).
Scene sizes_layout(double size) {
    const double cell = std::max(8.0, std::ceil(4 * size + 6));
    Scene s = pixel_scene("brush_sizes", int(4 * cell), int(2 * cell));
    const double offsets[][2] = {{0.0, 0.0}, {0.25, 0.5}, {0.5, 0.125}, {0.37, 0.81}};
    const double degrees[] = {0, 30, 45, 80};
    for (int k = 0; k < 4; ++k) {
        const glm::dvec2 c(std::floor((k + 0.5) * cell) + offsets[k][0],
                           std::floor(0.5 * cell) + offsets[k][1]);
        s.primitives.push_back(point(c, size));
    }
    for (int k = 0; k < 4; ++k) {
        const glm::dvec2 c((k + 0.5) * cell + 0.13, 1.5 * cell + 0.31);
        const double t = degrees[k] * std::numbers::pi / 180;
        const glm::dvec2 d = 1.5 * size * glm::dvec2(std::cos(t), std::sin(t));
        s.primitives.push_back(line(c - d, c + d, size, LineCap::Butt));
    }
    return s;
}

// shapes: points of 6-48 px in two colours, the larger ones over an opaque triangle, for the
// brush shapes.
Scene shapes_layout() {
    Scene s = pixel_scene("brush_shapes", 256, 96);
    s.primitives.push_back(
        build::triangle({70, 2, 0}, {252, 2, 0}, {252, 94, 0}, {0.35, 0.35, 0.45, 1}));
    const double sizes[] = {6, 12, 24, 48};
    double x = 6;
    for (double size : sizes) {
        s.primitives.push_back(point({x + 0.5 * size + 0.3, 24.4}, size, {1, 0.85, 0.3, 1}));
        s.primitives.push_back(point({x + 0.5 * size + 0.6, 70.2}, size, {0.4, 0.9, 1, 1}));
        x += size + 10;
    }
    return s;
}

// ---- The brushes ------------------------------------------------------------------------------

gl::BrushTexture to_texture(const std::vector<ref::BrushLevel>& levels) {
    gl::BrushTexture t;
    for (const ref::BrushLevel& l : levels) {
        t.sizes.push_back(l.size);
        t.levels.push_back(l.alpha);
    }
    return t;
}

// The brushes the scene needs: the point brush, and a line-end brush per cap kind used.
gl::BrushSet make_brushes(const Scene& scene, ref::BrushShape shape, int size, bool mipmaps,
                          int supersample, int threads) {
    gl::BrushSet set;
    set.supersample = supersample;
    bool points = false, caps[3] = {false, false, false};
    for (const Primitive& p : scene.primitives) {
        if (p.type == PrimitiveType::Point) points = true;
        if (p.type == PrimitiveType::Line) caps[int(p.caps)] = true;
    }
    if (points)
        set.point = to_texture(
            ref::brush_levels(shape, false, LineCap::Butt, size, mipmaps, threads, supersample));
    for (int c = 0; c < 3; ++c)
        if (caps[c])
            set.ends[c] = to_texture(
                ref::brush_levels(shape, true, LineCap(c), size, mipmaps, threads, supersample));
    return set;
}

// The lines and points in draw order in window space, from the reference's window primitives
// (to_window: transformed and clipped to near..far in double), as smooth_lines draws them.
struct Strokes {
    std::vector<gl::BrushStroke> strokes;
    std::vector<std::size_t> sources; // scene index of each stroke
};

Strokes strokes_of(const Scene& scene, const ref::WindowScene& ws, bool reverse) {
    Strokes s;
    std::vector<const ref::WindowPrimitive*> order;
    for (const auto& w : ws.primitives)
        if (!w.continues && scene.primitives[w.source].type != PrimitiveType::Triangle)
            order.push_back(&w);
    if (reverse) std::reverse(order.begin(), order.end());
    for (const ref::WindowPrimitive* w : order) {
        const Primitive& p = scene.primitives[w->source];
        gl::BrushStroke bs;
        gl::Stroke& st = bs.stroke;
        st.color = glm::vec4(p.color);
        st.is_line = p.type == PrimitiveType::Line;
        if (st.is_line) {
            st.size = float(p.width);
            bs.caps = p.caps;
            const glm::dvec2 a = w->segment_a, b = w->segment_b;
            st.a = {a, w->depth.at(a.x, a.y)};
            st.b = {b, w->depth.at(b.x, b.y)};
        } else {
            st.size = float(p.size);
            st.a = {w->center, w->depth.c};
        }
        s.strokes.push_back(bs);
        s.sources.push_back(w->source);
    }
    return s;
}

// The exact coverage of each stroke's shape, in draw order (composite.h's footprints; points
// of a square, star or ring brush get that shape's exact coverage instead of the disc's, and
// the disc's is not computed for them).
std::vector<ref::Footprint> shaped_footprints(const Scene& scene, const ref::WindowScene& ws,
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

// ---- Measures ---------------------------------------------------------------------------------

// --check: where the brush matches the primitives (sizes from T/4 to T/2 pixels: the matched
// size T/2, or minified at most 2x), the edge RMSE against the composite of exact coverage is
// at most this. The texture's texel grid is not the pixel grid: interpolating a box-filtered
// image between texels is a box convolved with a tent, worst when a pixel centre falls on a
// texel corner. Measured on llvmpipe (osmesa and egl): the sizes layout, T = 4..128, linear and
// trilinear with mipmaps, at most 0.049; one point centred on a pixel centre (the worst offset)
// 0.112-0.131 for 4-32 px, lines at most 0.009. The bound is the worst with a third more.
// Nearest filtering measures 0.19-0.26 and fails.
constexpr double kEdgeRmseBound = 0.175;
// ... and each primitive drawn alone sums to its exact area within 3% (issue 12; measured at
// most 2.9%, linear at T = 8, and 1.1% trilinear).
constexpr double kSumTolerance = 0.03;

// The largest brush: each level is filtered as an RGBA float image of n x n texels (16 B a
// texel, 268 MB at 4096), and the study ends at 256.
constexpr int kMaxBrushSize = 4096;
// The sizes layout's window is 16 S + 24 by 8 S + 12 px for size S: 128 px is a 2072 x 1036
// window (a few seconds of exact reference); 512 px would be 8216 x 4108 (39 s, 3.8 GB
// measured), which no one asks for by accident.
constexpr double kMaxSizesLayoutSize = 128;

// The sizes --check holds for: from a quarter to half the brush's texels (over the
// supersampling), brushes of 4 texels and more.
std::string check_blocker(const Scene& scene, int brush_size, int supersample) {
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

} // namespace

int main(int argc, char** argv) {
    SampleApp app("texture_brush",
                  "Antialiased points and lines drawn as quads with alpha brush textures (book "
                  "10.5)");
    std::string brush_name = "disc", filter_name = "trilinear", blend = "over",
                pipeline_name = "shader", layout_name = "grid", mipmaps_flag = "on";
    int brush_size = 64, supersample = 1;
    double screen_size = 0;
    bool reverse = false, sums = false;
    app.cli()
        .add_option("--brush-size", brush_size,
                    "brush texture size in texels (level 0 is T x T; a power of two with "
                    "mipmaps); the shape fills its inner half, so it matches points and lines of "
                    "T/2 px")
        ->capture_default_str();
    app.cli()
        .add_option("--supersample", supersample,
                    "texels per pixel the brush is filtered for: 1, each texel the exact area of "
                    "the shape in it; 2, the shape filtered with a box of 2 x 2 texels (one "
                    "pixel) and drawn with a level-of-detail bias of -1, so the brush matches "
                    "at T/4 px")
        ->capture_default_str()
        ->check(CLI::IsMember({1, 2}));
    app.cli()
        .add_option("--brush", brush_name,
                    "the brush: disc (box-filtered disc), gaussian (Gaussian-filtered), square, "
                    "star, ring (points; lines take the disc's box filter)")
        ->capture_default_str()
        ->check(CLI::IsMember({"disc", "gaussian", "square", "star", "ring"}));
    app.cli()
        .add_option("--texture-filter", filter_name,
                    "the reconstruction: nearest, linear, trilinear (GL_LINEAR_MIPMAP_LINEAR)")
        ->capture_default_str()
        ->check(CLI::IsMember({"nearest", "linear", "trilinear"}));
    app.cli()
        .add_option("--mipmaps", mipmaps_flag,
                    "on: every level, filtered from the shape (nearest and linear then pick the "
                    "nearest level); off: level 0 alone (not with trilinear)")
        ->capture_default_str()
        ->check(CLI::IsMember({"on", "off"}));
    app.cli()
        .add_option("--blend", blend,
                    "over: GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA; add: GL_SRC_ALPHA, GL_ONE")
        ->capture_default_str()
        ->check(CLI::IsMember({"over", "add"}));
    app.cli()
        .add_option("--pipeline", pipeline_name,
                    "fixed: glTexEnv(GL_MODULATE) and client arrays (the book's way); shader: "
                    "the equivalent GLSL program")
        ->capture_default_str()
        ->check(CLI::IsMember({"fixed", "shader"}));
    app.cli()
        .add_option("--layout", layout_name,
                    "the default scene: grid (lines 1-8 px at 0-90 degrees with each cap kind, "
                    "points 1-32 px), sizes (points and lines of --screen-size px), shapes "
                    "(points 6-48 px over a triangle); with --check and no --layout: sizes, "
                    "the sizes the check holds for")
        ->capture_default_str()
        ->check(CLI::IsMember({"grid", "sizes", "shapes"}));
    app.cli()
        .add_option("--screen-size", screen_size,
                    "the sizes layout's point size and line width in pixels (default: the "
                    "brush's matched size, --brush-size / 2), at most " +
                        std::to_string(int(kMaxSizesLayoutSize)) + " px")
        ->check(CLI::Range(0.25, kMaxSizesLayoutSize));
    app.cli().add_flag("--reverse", reverse, "draw the lines and points in reverse order");
    app.cli().add_flag("--sums", sums,
                       "also draw each point and line alone and report its summed alpha against "
                       "its exact area (--json: per_primitive; --check implies it)");
    app.cli().footer("Without --scene or --builtin: the --layout scene (grid).");

    return app.run(argc, argv, [&](SampleApp& app) {
        ref::BrushShape shape = ref::BrushShape::Disc;
        ref::brush_from_name(brush_name, shape);
        const bool mipmaps = mipmaps_flag == "on";
        const gl::BrushFilter filter = filter_name == "nearest"  ? gl::BrushFilter::Nearest
                                       : filter_name == "linear" ? gl::BrushFilter::Linear
                                                                 : gl::BrushFilter::Trilinear;
        if (filter == gl::BrushFilter::Trilinear && !mipmaps)
            throw BadInput("--texture-filter trilinear with --mipmaps off: trilinear filtering "
                           "blends two mipmap levels");
        if (brush_size < 2 || brush_size > kMaxBrushSize)
            throw BadInput("--brush-size " + std::to_string(brush_size) + ": 2 to " +
                           std::to_string(kMaxBrushSize) +
                           " texels (the brush is made on the CPU, 16 bytes a texel while it is "
                           "filtered)");
        if (mipmaps && (brush_size & (brush_size - 1)))
            throw BadInput("--brush-size " + std::to_string(brush_size) +
                           ": not a power of two, which mipmaps need (each level half the last; "
                           "or --mipmaps off)");
        const double matched = 0.5 * brush_size / supersample;
        // --check holds for brushes drawn at their matched size (check_blocker): its own
        // default scene is the one of that size, so that the defaults are a valid --check.
        if (app.options().check && app.cli().count("--layout") == 0) layout_name = "sizes";
        if (app.cli().count("--screen-size") > 0 && layout_name != "sizes")
            throw BadInput("--screen-size sets the sizes layout's size: it needs --layout sizes");
        if (layout_name == "sizes" && !(screen_size > 0) && matched > kMaxSizesLayoutSize)
            throw BadInput("--layout sizes at the matched size of --brush-size " +
                           std::to_string(brush_size) + " (" + std::to_string(int(matched)) +
                           " px) needs a " + std::to_string(int(16 * matched + 24)) + " x " +
                           std::to_string(int(8 * matched + 12)) + " window: at most " +
                           std::to_string(int(kMaxSizesLayoutSize)) +
                           " px (give --screen-size or a smaller --brush-size)");
        const Scene scene = app.scene([&] {
            if (layout_name == "sizes")
                return sizes_layout(screen_size > 0 ? screen_size : matched);
            if (layout_name == "shapes") return shapes_layout();
            return grid_layout();
        });
        if (app.options().check) {
            sums = true; // the check includes each primitive's summed coverage
            if (const std::string why = check_blocker(scene, brush_size, supersample); !why.empty())
                throw BadInput(why);
        }
        // GL memory per pixel: the RGBA8 target with depth24/stencil8 (8 B) and its float
        // read-back (16 B).
        const FrameNeeds needs{scene.width, scene.height, 24.0, 0, 0};
        auto ctx = app.context(scene, needs);
        const gl::Functions& gl = ctx->gl();
        GLint max_texture = 0;
        gl.GetIntegerv(GL_MAX_TEXTURE_SIZE, &max_texture);
        ctx->check();
        if (brush_size > max_texture)
            throw BadInput("--brush-size " + std::to_string(brush_size) +
                           " exceeds this driver's GL_MAX_TEXTURE_SIZE " +
                           std::to_string(max_texture));
        const gl::Caps caps = gl::probe_caps(*ctx);

        Scene triangles = scene;
        std::erase_if(triangles.primitives,
                      [](const Primitive& p) { return p.type != PrimitiveType::Triangle; });
        const ref::WindowScene ws = ref::to_window(scene, {0, 0}, 0, app.options().threads);
        const Strokes strokes = strokes_of(scene, ws, reverse);
        const gl::BrushSet brushes =
            make_brushes(scene, shape, brush_size, mipmaps, supersample, app.options().threads);
        gl::SceneRenderer opaque(*ctx, triangles);
        gl::BrushStrokes drawer(*ctx, strokes.strokes, brushes, filter, mipmaps,
                                pipeline_name == "fixed" ? gl::BrushPipeline::Fixed
                                                         : gl::BrushPipeline::Shader,
                                scene.width, scene.height);
        gl::Framebuffer target(*ctx, {.width = scene.width,
                                      .height = scene.height,
                                      .samples = 1,
                                      .color = gl::ColorFormat::RGBA8,
                                      .depth = true});
        const bool add = blend == "add";

        // --- The technique: opaque geometry first, then the brushes blended. ---
        // alpha_is_coverage: the alpha channel takes the fragment's alpha itself (GL_ONE,
        // GL_ZERO), for measuring one primitive's coverage; otherwise it blends like RGB.
        auto draw_brushes = [&](const std::function<void()>& draw, bool alpha_is_coverage) {
            gl.Enable(GL_BLEND);
            const GLenum dst = add ? GL_ONE : GL_ONE_MINUS_SRC_ALPHA;
            if (alpha_is_coverage)
                gl.BlendFuncSeparate(GL_SRC_ALPHA, dst, GL_ONE, GL_ZERO);
            else
                gl.BlendFunc(GL_SRC_ALPHA, dst);
            gl.Enable(GL_DEPTH_TEST);
            gl.DepthFunc(GL_LESS);
            gl.DepthMask(GL_FALSE); // brushes never hide one another
            draw();                 // textured quads, GL_MODULATE (gl/brush_strokes.h)
            gl.DepthMask(GL_TRUE);
            gl.Disable(GL_DEPTH_TEST);
            gl.Disable(GL_BLEND);
            ctx->check();
        };
        auto render_frame = [&] {
            target.bind();
            opaque.clear(scene);
            opaque.draw();
            draw_brushes([&] { drawer.draw(); }, false);
            return target.read_rgba();
        };
        // ------------------------------------------------------------------------------------

        Outcome out;
        out.technique = "texture_brush";
        out.settings = {{"brush", brush_name},
                        {"brush_size", brush_size},
                        {"texture_filter", filter_name},
                        {"mipmaps", mipmaps},
                        {"blend", blend},
                        {"pipeline", pipeline_name},
                        {"reverse", reverse},
                        {"supersample", supersample}};
        if (app.options().scene_file.empty() && app.options().builtin.empty()) {
            out.settings["layout"] = layout_name;
            if (layout_name == "sizes")
                out.settings["screen_size"] = screen_size > 0 ? screen_size : matched;
        }
        out.frame_ms = app.time_frames([&] { out.image = render_frame(); });

        // The reference: each primitive's exact coverage as alpha, blended the same way onto
        // the GL's own triangles (emulated).
        const ref::Blend mode = add ? ref::Blend::Add : ref::Blend::Over;
        const Image base = app.predicted_aliased(*ctx, triangles);
        std::vector<ref::Footprint> prints =
            shaped_footprints(scene, ws, shape, app.options().threads);
        const ref::CompositeOptions co{.reverse = reverse,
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
        int textures = brushes.point.levels.empty() ? 0 : 1, levels = 0;
        for (const gl::BrushTexture* t :
             {&brushes.point, &brushes.ends[0], &brushes.ends[1], &brushes.ends[2]}) {
            textures += t != &brushes.point && !t->levels.empty();
            levels = std::max(levels, int(t->levels.size()));
        }
        j["brush"] = {{"textures", textures},
                      {"levels", levels}, // each texture's mipmap levels (1 without mipmaps)
                      {"matched_size_px", matched},
                      {"quads", drawer.vertex_count() / 6},
                      {"max_texture_size", max_texture},
                      {"driver_point_smooth_fractional", caps.point_smooth.fractional()}};

        // Per primitive: drawn alone onto transparent black with the alpha channel taking the
        // fragment's alpha: the summed alpha over the colour's alpha is its summed coverage.
        double worst_sum = 0;
        if (sums) {
            nlohmann::json per = nlohmann::json::array();
            for (std::size_t k = 0; k < strokes.sources.size(); ++k) {
                target.bind();
                gl.ClearColor(0, 0, 0, 0);
                gl.ClearDepth(1);
                gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
                draw_brushes([&] { drawer.draw_one(k); }, true);
                const Image im = target.read_rgba();
                const Primitive& p = scene.primitives[strokes.sources[k]];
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
                    if (f.source == strokes.sources[k]) ideal = f.sum();
                const bool is_line = p.type == PrimitiveType::Line;
                if (ideal > 0) worst_sum = std::max(worst_sum, std::abs(gl_sum / ideal - 1));
                per.push_back({{"index", strokes.sources[k]},
                               {"type", is_line ? "line" : "point"},
                               {"size", is_line ? p.width : p.size},
                               {"caps", is_line ? cap_name(p.caps) : "none"},
                               {"gl_coverage", gl_sum},
                               {"ideal_area", ideal},
                               {"partial_pixels", partial}});
            }
            j["per_primitive"] = per;
            j["worst_sum_error"] = worst_sum;
        }
        const bool pass =
            jd.reference.edge.rmse <= kEdgeRmseBound && (!sums || worst_sum <= kSumTolerance);
        j["check"] = {{"edge_rmse", jd.reference.edge.rmse},
                      {"bound", kEdgeRmseBound},
                      {"sum_tolerance", kSumTolerance},
                      {"pass", pass}};
        // Written once every GL step is done: a GL error above leaves no file.
        app.write_outputs(out, aliased);
        if (app.options().json) {
            std::printf("%s\n", json_text(j).c_str());
        } else {
            app.print_result(out, jd, scene, *ctx);
            std::printf("  brush %s %d texels, %s%s, %zu quads%s\n", brush_name.c_str(), brush_size,
                        filter_name.c_str(), mipmaps ? " mipmapped" : "", drawer.vertex_count() / 6,
                        sums ? (", worst summed coverage " +
                                std::to_string(100 * worst_sum).substr(0, 5) + "%")
                                   .c_str()
                             : "");
        }
        if (app.options().check && !pass) {
            std::fprintf(stderr,
                         "texture_brush: edge rmse %.5f against render_composited (bound %.4f)"
                         "%s\n",
                         jd.reference.edge.rmse, kEdgeRmseBound,
                         sums ? (", worst summed coverage " + std::to_string(worst_sum)).c_str()
                              : "");
            return kExitFailure;
        }
        return kExitOk;
    });
}
