// smooth_lines — antialiased lines and points by coverage as alpha (book section 10.4).
//
// The opaque triangles are drawn first. Then every line with GL_LINE_SMOOTH and every point
// with GL_POINT_SMOOTH, as real GL_LINES / GL_POINTS of glLineWidth / glPointSize: the driver
// turns each fragment's coverage into alpha, and blending puts it onto what is there,
// GL_SRC_ALPHA with GL_ONE_MINUS_SRC_ALPHA (`over`, the area model) or GL_ONE (`add`, the
// stroke display's model). Depth test on and depth mask off, so that opaque geometry hides the
// lines but the lines never hide one another (--depth-mask on is the book's wrong way).
//
// Judged against render_composited (reference/composite.h): each primitive's own exact coverage
// blended the same way, i.e. what a perfect smoothing GL computes, and also against the beam
// model and the visible-area image render_exact, whose difference at crossings is the method's
// approximation.
#include "app/sample_app.h"
#include "app/tool_main.h"
#include "core/errors.h"
#include "core/json_text.h"
#include "gl/caps.h"
#include "gl/framebuffer.h"
#include "gl/functions.h"
#include "gl/scene_renderer.h"
#include "gl/smooth_strokes.h"
#include "image/compare.h"
#include "reference/composite.h"
#include "reference/reference.h"
#include "scene/build.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

using namespace aa;

namespace {

// ---- Built-in layouts (--layout) ------------------------------------------------------------

const glm::dvec4 kWhite{1, 1, 1, 1}, kBackground{0.1, 0.1, 0.1, 1};

// Scenes in pixel units (scene/build.h), on the layouts' background; z for the depth test.
Scene pixel_scene(const std::string& name, int w, int h) {
    return build::pixel_scene(name, w, h, kBackground);
}
Primitive line(glm::dvec2 a, glm::dvec2 b, double width, glm::dvec4 color, double z = 0) {
    return build::line({a, z}, {b, z}, width, color);
}
Primitive point(glm::dvec2 c, double size, glm::dvec4 color) {
    return build::point({c, 0}, size, color);
}

// The widths and angles the issue asks for: 0.5..8 px, 0..90 degrees in 5-degree steps, each
// line alone in its 26-px cell (16 px long), and a row of points 0.5..8 px.
const double kWidths[] = {0.5, 1, 1.5, 2, 3, 4, 6, 8};
constexpr int kAngleStep = 5, kCell = 26;
constexpr double kLength = 16;

// lines_only: the grid without the points and below-1-px widths, which drivers may not smooth
// (llvmpipe: smooth widths from 1 px, hard-edged points): the driver line check's scene.
Scene grid_layout(bool lines_only = false) {
    const int columns = 90 / kAngleStep + 1, rows = int(std::size(kWidths)) + 1;
    Scene s = pixel_scene(lines_only ? "smooth_lines_only" : "smooth_grid", columns * kCell,
                          rows * kCell);
    for (int r = lines_only ? 1 : 0; r < int(std::size(kWidths)); ++r)
        for (int c = 0; c < columns; ++c) {
            // Off the pixel grid by a non-dyadic amount: no line is aligned by accident.
            const glm::dvec2 centre((c + 0.5) * kCell + 0.17, (r + 1.5) * kCell + 0.29);
            const double t = c * kAngleStep * std::numbers::pi / 180;
            const glm::dvec2 d = 0.5 * kLength * glm::dvec2(std::cos(t), std::sin(t));
            s.primitives.push_back(line(centre - d, centre + d, kWidths[r], kWhite));
        }
    for (int k = 0; k < int(std::size(kWidths)) && !lines_only; ++k)
        s.primitives.push_back(
            point({(2 * k + 1.5) * kCell + 0.21, 0.5 * kCell + 0.33}, kWidths[k], kWhite));
    return s;
}

// >= 100 lines from one point (the book's "many lines close together"): moire.
Scene fan_layout() {
    Scene s = pixel_scene("smooth_fan", 256, 256);
    s.background = {0, 0, 0, 1};
    constexpr int kLines = 120;
    for (int k = 0; k < kLines; ++k) {
        const double t = (k + 0.5) / kLines * 0.5 * std::numbers::pi;
        s.primitives.push_back(
            line({2.3, 2.7}, glm::dvec2(2.3, 2.7) + 250.0 * glm::dvec2(std::cos(t), std::sin(t)),
                 1.0, kWhite));
    }
    return s;
}

// Opaque squares and crossing lines under the depth test: lines in one plane cross each other
// (depth mask on: the later one loses its crossing) and pass behind / in front of a square.
Scene crossings_layout() {
    Scene s = pixel_scene("smooth_crossings", 192, 128);
    s.depth_test = true;
    Primitive a, b;
    a.type = b.type = PrimitiveType::Triangle;
    const glm::dvec4 grey{0.45, 0.45, 0.5, 1};
    a.vertices = {{120, 20, 0.5}, {176, 20, 0.5}, {176, 108, 0.5}};
    b.vertices = {{120, 20, 0.5}, {176, 108, 0.5}, {120, 108, 0.5}};
    a.color = b.color = grey;
    s.primitives = {a, b};
    const glm::dvec4 colours[] = {{1, 0.9, 0.3, 1}, {0.3, 0.9, 1, 1}, {1, 0.4, 0.6, 1}};
    for (int k = 0; k < 12; ++k) {
        const double y = 10 + k * 9.3;
        const double z = k % 3 == 2 ? 0.9 : 0.0; // every third line in front of the square
        s.primitives.push_back(
            line({6, y}, {186, 128 - y}, 1.0 + 0.5 * (k % 4), colours[k % 3], z));
    }
    for (int k = 0; k < 6; ++k)
        s.primitives.push_back(line({10.0 + 18 * k, 4}, {30.0 + 18 * k, 124}, 2.0, kWhite, 0.0));
    return s;
}

// Long slanted lines, each alone: roping (the displayed cross-section's variation along a line).
Scene roping_layout() {
    Scene s = pixel_scene("smooth_roping", 256, 336);
    s.background = {0, 0, 0, 1};
    const double degrees[] = {3, 7, 12, 18, 24, 30};
    for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 2; ++c) {
            const double t = degrees[r] * std::numbers::pi / 180;
            const glm::dvec2 a(c * 128 + 10.37, r * 56 + 3.21);
            s.primitives.push_back(
                line(a, a + 100.0 * glm::dvec2(std::cos(t), std::sin(t)), c + 1.0, kWhite));
        }
    return s;
}

Scene layout(const std::string& name) {
    if (name == "roping") return roping_layout();
    if (name == "fan") return fan_layout();
    if (name == "crossings") return crossings_layout();
    if (name == "lines") return grid_layout(true);
    return grid_layout();
}

// ---- The driver path: real GL_LINES and GL_POINTS --------------------------------------------

// The sizes the driver smooths (GL_SMOOTH_LINE_WIDTH_RANGE, GL_SMOOTH_POINT_SIZE_RANGE).
// Sizes outside are CLAMPED into the range, as GL itself does with a width it cannot draw,
// with one warning line per run naming the first: refusing them would refuse the default
// scene on llvmpipe, whose smooth lines start at 1 px. The judgement still uses the scene's
// own sizes, so a clamped line shows as error (README of the sample).
struct SmoothRanges {
    float lines[2] = {0, 0}, points[2] = {0, 0};
    int clamped = 0;
    std::string first; // the first one clamped, for the warning
};

SmoothRanges smooth_ranges(gl::Context& ctx, const Scene& scene) {
    SmoothRanges r;
    ctx.gl().GetFloatv(GL_SMOOTH_LINE_WIDTH_RANGE, r.lines);
    ctx.gl().GetFloatv(GL_SMOOTH_POINT_SIZE_RANGE, r.points);
    ctx.check();
    for (std::size_t k = 0; k < scene.primitives.size(); ++k) {
        const Primitive& p = scene.primitives[k];
        if (p.type == PrimitiveType::Triangle) continue;
        const bool is_line = p.type == PrimitiveType::Line;
        const double v = is_line ? p.width : p.size;
        const float* range = is_line ? r.lines : r.points;
        if (v >= range[0] && v <= range[1]) continue;
        if (r.clamped++ == 0) {
            char buf[256];
            std::snprintf(buf, sizeof buf, "primitives[%zu].%s %g outside %s [%g, %g]", k,
                          is_line ? "width" : "size", v,
                          is_line ? "GL_SMOOTH_LINE_WIDTH_RANGE" : "GL_SMOOTH_POINT_SIZE_RANGE",
                          double(range[0]), double(range[1]));
            r.first = buf;
        }
    }
    return r;
}

// The lines and points in draw order, in window space, for gl::SmoothStrokes: the segments
// and centres of the reference's window primitives (to_window: transformed and clipped to
// near..far in double), sizes clamped into the driver's smooth ranges.
struct Strokes {
    std::vector<gl::Stroke> strokes;
    std::vector<std::size_t> sources; // scene index of each stroke
};

Strokes strokes_of(const Scene& scene, const ref::WindowScene& ws, bool reverse,
                   const SmoothRanges& ranges) {
    Strokes s;
    std::vector<const ref::WindowPrimitive*> order;
    for (const auto& w : ws.primitives) // a round cap's discs (continues) are not strokes
        if (scene.primitives[w.source].type != PrimitiveType::Triangle && !w.continues)
            order.push_back(&w);
    if (reverse) std::reverse(order.begin(), order.end());
    for (const ref::WindowPrimitive* w : order) {
        const Primitive& p = scene.primitives[w->source];
        gl::Stroke st;
        st.color = glm::vec4(p.color);
        st.is_line = p.type == PrimitiveType::Line;
        if (st.is_line) {
            st.size = std::clamp(float(p.width), ranges.lines[0], ranges.lines[1]);
            const glm::dvec2 a = w->segment_a, b = w->segment_b;
            st.a = {a, w->depth.at(a.x, a.y)};
            st.b = {b, w->depth.at(b.x, b.y)};
        } else {
            st.size = std::clamp(float(p.size), ranges.points[0], ranges.points[1]);
            st.a = {w->center, w->depth.c};
        }
        s.strokes.push_back(st);
        s.sources.push_back(w->source);
    }
    return s;
}

// --check: the edge RMSE against render_composited may be at most this on the driver path.
// Measured on llvmpipe (Mesa 22.3.6, osmesa and egl alike, every hint, over and add, in both
// orders): 0.0150 on the `lines` layout, 0.0190 on `fan`, 0.0089 on `crossings`; the bound
// leaves a third more. --depth-mask on measures 0.14-0.23 and fails, as it should.
constexpr double kDriverEdgeRmseBound = 0.025;

// The shader path computes the exact area; what is left is RGBA8 rounding of each blend (half
// a step per channel and primitive) and float positions: the 2/255.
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

// Why the driver path cannot be checked on this scene ("" when it can): the caps probe's
// measured smoothing (not the driver's word) and the smooth size ranges.
std::string driver_check_blocker(const gl::Caps& caps, bool has_lines, bool has_points,
                                 const SmoothRanges& ranges, const Scene& scene) {
    for (std::size_t k = 0; k < scene.primitives.size(); ++k)
        if (scene.primitives[k].caps != LineCap::Butt)
            return "primitives[" + std::to_string(k) + "] has " +
                   cap_name(scene.primitives[k].caps) +
                   " caps, which GL_LINES do not draw: no driver check";
    if (has_lines && !caps.line_smooth.fractional())
        return "GL_LINE_SMOOTH gives no fractional coverage on this driver (caps probe)";
    if (has_points && !caps.point_smooth.fractional())
        return "GL_POINT_SMOOTH draws hard-edged points on this driver (caps probe: " +
               std::to_string(caps.point_smooth.covered_pixels) +
               " pixels covered, none partially): no driver point check";
    if (ranges.clamped)
        return std::to_string(ranges.clamped) +
               " sizes lie outside the driver's smooth ranges (clamped): no driver check";
    return "";
}

GLenum hint_of(const std::string& h) {
    return h == "fastest" ? GL_FASTEST : h == "nicest" ? GL_NICEST : GL_DONT_CARE;
}

// ---- Measures -----------------------------------------------------------------------------------

// RMSE over the pixels of `mask` (all four channels), 0 for an empty mask.
double masked_rmse(const Image& a, const Image& b, const std::vector<std::uint8_t>& mask) {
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

// ---- Gamma (book 10.4): what a display shows ---------------------------------------------------

// A CRT's intensity is about v^2.2 of the value it is sent; a gamma correction G sends
// v^(1/G), so the display shows v^(2.2/G): G = 2.2 shows the framebuffer linearly (coverage
// blended linearly looks right), smaller G darkens partial coverage (roping, moire), larger
// G brightens it (washed out).
constexpr double kCrtGamma = 2.2;
const double kDisplayGammas[] = {1.0, 1.6, 2.2, 2.8};

double srgb_encode(double v) {
    return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
}
double srgb_decode(double v) {
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

// The mean of R, G, B of every pixel after f: the displayed intensity, one value a pixel.
template <class F> std::vector<double> intensity(const Image& im, F f) {
    std::vector<double> out(std::size_t(im.width) * im.height);
    for (int j = 0; j < im.height; ++j)
        for (int i = 0; i < im.width; ++i) {
            const glm::vec4 c = im.at(i, j);
            out[std::size_t(j) * im.width + i] = (f(c.r) + f(c.g) + f(c.b)) / 3;
        }
    return out;
}

struct DisplayMeasures {
    double roping_mean = 0, roping_max = 0; // relative spread of the cross-section sums
    int roping_lines = 0;                   // the isolated lines it was measured on
    double moire = 0;                       // RMS of the 8x8-block means of the displayed error
    double edge_bias = 0;                   // mean displayed error on edge pixels (> 0: washed out)
};

// Roping: for each line alone in its box (no other primitive's footprint there), the sum of
// the displayed intensity above the background across the line, column by column (row by row
// for steep lines), over the columns that cross the whole cross-section away from the ends,
// normalised by the line colour's intensity; roping = (max - min) / mean of those sums. A
// linear display of exact area coverage gives 0 (every column holds width / cos(angle)).
// Moire: the displayed error (display minus the ideal intensity, the composite read
// linearly) averaged over 8 x 8 blocks, RMS over the blocks: the eye integrates pixel-scale
// error, and a block mean keeps the low-frequency beat patterns of many close lines while
// shrinking uncorrelated per-pixel error eightfold.
DisplayMeasures display_measures(const std::vector<double>& shown, const std::vector<double>& ideal,
                                 const Scene& scene, const ref::WindowScene& ws,
                                 const std::vector<ref::Footprint>& prints,
                                 const ref::CompositeResult& area, double shown_bg,
                                 const std::function<double(double)>& show) {
    DisplayMeasures m;
    const int W = scene.width, H = scene.height;
    for (const ref::Footprint& f : prints) {
        const Primitive& p = scene.primitives[f.source];
        if (p.type != PrimitiveType::Line || f.w == 0) continue;
        bool alone = true;
        for (int y = f.y0; y < f.y0 + f.h && alone; ++y)
            for (int x = f.x0; x < f.x0 + f.w && alone; ++x)
                alone = !area.overlap_mask[std::size_t(y) * W + x];
        const ref::WindowPrimitive* w = nullptr;
        for (const auto& c : ws.primitives)
            if (c.source == f.source && !c.continues) w = &c;
        if (!alone || !w) continue;
        const glm::dvec2 a = w->segment_a, b = w->segment_b;
        const bool columns = std::abs(b.x - a.x) >= std::abs(b.y - a.y);
        const double lo = columns ? std::min(a.x, b.x) : std::min(a.y, b.y);
        const double hi = columns ? std::max(a.x, b.x) : std::max(a.y, b.y);
        const double reach = p.width + 2; // the ends' footprint, and a pixel more
        const double full = (show(p.color.r) + show(p.color.g) + show(p.color.b)) / 3 - shown_bg;
        if (!(std::abs(full) > 1e-6)) continue;
        std::vector<double> sums;
        for (int k = int(std::ceil(lo + reach)); k + 1 <= int(std::floor(hi - reach)); ++k) {
            double sum = 0;
            const int n = columns ? f.h : f.w;
            for (int t = 0; t < n; ++t) {
                const int x = columns ? k : f.x0 + t, y = columns ? f.y0 + t : k;
                if (x < 0 || y < 0 || x >= W || y >= H) continue;
                sum += shown[std::size_t(y) * W + x] - shown_bg;
            }
            sums.push_back(sum / full);
        }
        if (sums.size() < 8) continue;
        double mean = 0;
        for (double v : sums)
            mean += v;
        mean /= double(sums.size());
        const auto [mn, mx] = std::minmax_element(sums.begin(), sums.end());
        const double r = (*mx - *mn) / mean;
        m.roping_mean += r;
        m.roping_max = std::max(m.roping_max, r);
        ++m.roping_lines;
    }
    if (m.roping_lines) m.roping_mean /= m.roping_lines;
    double sq = 0;
    int blocks = 0;
    for (int by = 0; by + 8 <= H; by += 8)
        for (int bx = 0; bx + 8 <= W; bx += 8) {
            double e = 0;
            for (int y = by; y < by + 8; ++y)
                for (int x = bx; x < bx + 8; ++x)
                    e += shown[std::size_t(y) * W + x] - ideal[std::size_t(y) * W + x];
            sq += (e / 64) * (e / 64);
            ++blocks;
        }
    m.moire = blocks ? std::sqrt(sq / blocks) : 0.0;
    double bias = 0;
    std::size_t n = 0;
    for (std::size_t k = 0; k < shown.size(); ++k)
        if (area.edge_mask[k]) bias += shown[k] - ideal[k], ++n;
    m.edge_bias = n ? bias / double(n) : 0.0;
    return m;
}

nlohmann::json to_json(const DisplayMeasures& m) {
    return {{"roping_mean", m.roping_mean},
            {"roping_max", m.roping_max},
            {"roping_lines", m.roping_lines},
            {"moire", m.moire},
            {"edge_bias", m.edge_bias}};
}

} // namespace

int main(int argc, char** argv) {
    SampleApp app("smooth_lines",
                  "Antialiased lines and points: GL_LINE_SMOOTH / GL_POINT_SMOOTH, coverage as "
                  "alpha (book 10.4)");
    std::string hint = "nicest", blend = "over", depth_mask = "off", coverage = "auto";
    std::string layout_name = "grid";
    bool reverse = false, line_sums = false, srgb = false, color_index = false;
    double display_gamma = 1.0;
    std::string ref_model = "area";
    app.cli()
        .add_option("--hint", hint, "GL_LINE_SMOOTH_HINT and GL_POINT_SMOOTH_HINT")
        ->capture_default_str()
        ->check(CLI::IsMember({"fastest", "nicest", "dont_care"}));
    app.cli()
        .add_option("--blend", blend,
                    "over: GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA (area model); add: GL_SRC_ALPHA, "
                    "GL_ONE (stroke display)")
        ->capture_default_str()
        ->check(CLI::IsMember({"over", "add"}));
    app.cli().add_flag("--reverse", reverse, "draw the lines and points in reverse order");
    app.cli()
        .add_option("--depth-mask", depth_mask,
                    "depth writes while drawing the lines (depth test on): off as the book says, "
                    "on to see the bad crossings")
        ->capture_default_str()
        ->check(CLI::IsMember({"on", "off"}));
    app.cli()
        .add_option("--coverage", coverage,
                    "driver: GL's smoothing; shader: the exact-coverage shader "
                    "(gl/coverage_shader.h); auto: driver where the caps probe measures smooth "
                    "coverage for the scene's lines and points and their sizes are in range, "
                    "else shader")
        ->capture_default_str()
        ->check(CLI::IsMember({"driver", "shader", "auto"}));
    app.cli()
        .add_option("--layout", layout_name,
                    "the default scene: grid (widths 0.5-8 x angles 0-90, points), lines (the "
                    "grid's lines of 1-8 px), fan (120 lines from one point), crossings (depth "
                    "test, opaque squares), roping (long slanted lines)")
        ->capture_default_str()
        ->check(CLI::IsMember({"grid", "lines", "fan", "crossings", "roping"}));
    app.cli().add_flag("--line-sums", line_sums,
                       "also draw each line and point alone and report its summed alpha against "
                       "its exact area (--json: per_primitive)");
    app.cli().add_flag("--srgb", srgb,
                       "an sRGB framebuffer with GL_FRAMEBUFFER_SRGB: blending in linear space, "
                       "stored sRGB-encoded (the files hold the encoded values)");
    app.cli()
        .add_option("--display-gamma", display_gamma,
                    "the image files show what a 2.2 display with this gamma correction shows: "
                    "each stored value v written as v^(1/G) (1: the framebuffer as it is)")
        ->capture_default_str()
        ->check(CLI::Range(0.5, 4.0));
    app.cli().add_flag("--color-index", color_index,
                       "emulate colour-index antialiasing: no blending, the coverage (4 bits) "
                       "picks one of 16 ramp entries from the background to the line's colour");
    app.cli()
        .add_option("--ref-model", ref_model,
                    "the model --ref-out and --diff-out show: area (render_composited, what "
                    "is judged), beam (the Gaussian beam model), exact (the visible-area image)")
        ->capture_default_str()
        ->check(CLI::IsMember({"area", "beam", "exact"}));
    app.cli().footer("Without --scene or --builtin: the --layout scene (grid).");

    return app.run(argc, argv, [&](SampleApp& app) {
        if (color_index && srgb)
            throw BadInput("--color-index with --srgb: colour-index mode has no sRGB framebuffer");
        const Scene scene = app.scene([&] { return layout(layout_name); });
        const std::string origin =
            app.options().scene_file.empty() ? scene.name : app.options().scene_file;
        // GL memory per pixel: the RGBA8 target with depth24/stencil8 (8 B) and its float
        // read-back (16 B), estimated from the formats.
        const FrameNeeds needs{scene.width, scene.height, 24.0, 0, 0};
        auto ctx = app.context(scene, needs);
        const gl::Caps caps = gl::probe_caps(*ctx);
        const SmoothRanges ranges = smooth_ranges(*ctx, scene);

        bool has_points = false, has_lines = false;
        Scene triangles = scene;
        std::erase_if(triangles.primitives,
                      [](const Primitive& p) { return p.type != PrimitiveType::Triangle; });
        for (const Primitive& p : scene.primitives)
            (p.type == PrimitiveType::Point ? has_points : has_lines) |=
                p.type != PrimitiveType::Triangle;

        // auto: the driver where the probe measured smooth coverage for what the scene has
        // and every size is in its range; else the exact-coverage shader (gl/coverage_shader.h).
        const std::string driver_blocker =
            driver_check_blocker(caps, has_lines, has_points, ranges, scene);
        const bool use_shader =
            coverage == "shader" || (coverage == "auto" && !driver_blocker.empty());
        const std::string blocker = use_shader ? "" : driver_blocker;
        if (!use_shader && ranges.clamped)
            std::fprintf(stderr,
                         "smooth_lines: warning: %s: %d sizes clamped into the driver's range "
                         "(first: %s)\n",
                         origin.c_str(), ranges.clamped, ranges.first.c_str());
        if (app.options().check && !blocker.empty()) throw Unavailable(blocker);

        const ref::WindowScene ws = ref::to_window(scene, {0, 0}, 0, app.options().threads);
        const Strokes strokes = strokes_of(scene, ws, reverse, ranges);
        gl::SceneRenderer opaque(*ctx, triangles);
        gl::SmoothStrokes drawer(*ctx, strokes.strokes, scene.width, scene.height);
        // The shader path: the same strokes in the same order, through SceneRenderer's
        // coverage shading (object space in; it clips and projects in double as for the
        // triangles), with the depth test GL_LESS as the driver path has it.
        auto stroke_scene = [&](std::vector<std::size_t> sources) {
            Scene s = scene;
            s.primitives.clear();
            for (std::size_t k : sources)
                s.primitives.push_back(scene.primitives[k]);
            s.depth_test = true;
            return s;
        };
        std::vector<std::size_t> stroke_sources;
        for (std::size_t k = 0; k < scene.primitives.size(); ++k)
            if (scene.primitives[k].type != PrimitiveType::Triangle) stroke_sources.push_back(k);
        if (reverse) std::reverse(stroke_sources.begin(), stroke_sources.end());
        if (!use_shader) stroke_sources = strokes.sources; // to_window drops near/far-clipped
        std::unique_ptr<gl::SceneRenderer> shaded;
        if (use_shader)
            shaded = std::make_unique<gl::SceneRenderer>(*ctx, stroke_scene(stroke_sources),
                                                         gl::Shading::Coverage);
        gl::Framebuffer target(*ctx, {.width = scene.width,
                                      .height = scene.height,
                                      .samples = 1, // smooth flags are ignored while multisampling
                                      .color = gl::ColorFormat::RGBA8,
                                      .depth = true});
        const gl::Functions& gl = ctx->gl();
        const bool add = blend == "add";
        // --srgb: the target's colour becomes a GL_SRGB8_ALPHA8 texture; with
        // GL_FRAMEBUFFER_SRGB GL decodes the destination before blending and encodes the
        // result (clears too), so blending happens in linear space.
        GLuint srgb_texture = 0;
        if (srgb) {
            gl.GenTextures(1, &srgb_texture);
            gl.BindTexture(GL_TEXTURE_2D, srgb_texture);
            gl.TexImage2D(GL_TEXTURE_2D, 0, GL_SRGB8_ALPHA8, scene.width, scene.height, 0, GL_RGBA,
                          GL_UNSIGNED_BYTE, nullptr);
            gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
            gl.BindTexture(GL_TEXTURE_2D, 0);
            target.bind();
            gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D,
                                    srgb_texture, 0);
            if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
                throw Unavailable("--srgb: an GL_SRGB8_ALPHA8 render target is incomplete here");
            ctx->check();
        }
        struct TextureGuard {
            const gl::Functions& gl;
            GLuint& id;
            ~TextureGuard() {
                if (id) gl.DeleteTextures(1, &id);
            }
        } srgb_guard{gl, srgb_texture};

        // alpha_is_coverage: the alpha channel takes the fragment's alpha itself (GL_ONE,
        // GL_ZERO), for measuring one primitive's coverage; otherwise it blends like RGB.
        auto draw_strokes = [&](const std::function<void()>& draw, bool alpha_is_coverage) {
            if (!use_shader) {
                gl.Enable(GL_LINE_SMOOTH);
                gl.Enable(GL_POINT_SMOOTH);
            }
            gl.Hint(GL_LINE_SMOOTH_HINT, hint_of(hint));
            gl.Hint(GL_POINT_SMOOTH_HINT, hint_of(hint));
            gl.Enable(GL_BLEND);
            const GLenum dst = add ? GL_ONE : GL_ONE_MINUS_SRC_ALPHA;
            if (alpha_is_coverage)
                gl.BlendFuncSeparate(GL_SRC_ALPHA, dst, GL_ONE, GL_ZERO);
            else
                gl.BlendFunc(GL_SRC_ALPHA, dst);
            gl.Enable(GL_DEPTH_TEST);
            gl.DepthFunc(GL_LESS);
            gl.DepthMask(depth_mask == "on" ? GL_TRUE : GL_FALSE);
            draw();
            gl.DepthMask(GL_TRUE);
            gl.Disable(GL_DEPTH_TEST);
            gl.Disable(GL_BLEND);
            gl.Disable(GL_POINT_SMOOTH);
            gl.Disable(GL_LINE_SMOOTH);
            ctx->check();
        };

        // --color-index (book 10.4, emulated: Mesa has no colour-index visuals). In index mode
        // there is no blending: a fragment's index has its low 4 bits replaced by its coverage,
        // and the colour map holds, for each line colour, a 16-entry ramp from the background
        // colour to it. So the last fragment decides the pixel, and its colour is background +
        // (line - background) x round(15 coverage) / 15, whatever lay underneath. Emulated: the
        // triangles are drawn and read back; then, colour cleared to 0 (depth kept), the lines
        // with blending off store (line colour, coverage); the ramp is applied on the CPU where
        // a line fragment was written (a non-zero colour: line colours must not be black).
        auto index_frame = [&] {
            const Image base = target.read_rgba();
            gl.ClearColor(0, 0, 0, 0);
            gl.Clear(GL_COLOR_BUFFER_BIT);
            gl.Enable(GL_DEPTH_TEST);
            gl.DepthFunc(GL_LESS);
            gl.DepthMask(depth_mask == "on" ? GL_TRUE : GL_FALSE);
            if (!use_shader) {
                gl.Enable(GL_LINE_SMOOTH);
                gl.Enable(GL_POINT_SMOOTH);
            }
            use_shader ? shaded->draw() : drawer.draw();
            gl.Disable(GL_LINE_SMOOTH);
            gl.Disable(GL_POINT_SMOOTH);
            gl.DepthMask(GL_TRUE);
            gl.Disable(GL_DEPTH_TEST);
            ctx->check();
            const Image strokes_only = target.read_rgba();
            Image im = base;
            const glm::vec3 bg(scene.background);
            for (int y = 0; y < im.height; ++y)
                for (int x = 0; x < im.width; ++x) {
                    const glm::vec4 l = strokes_only.at(x, y);
                    if (glm::vec3(l) == glm::vec3(0.0f)) continue; // no line fragment here
                    const float index = std::round(15.0f * l.a);   // the low 4 bits
                    im.set(x, y, glm::vec4(bg + (glm::vec3(l) - bg) * (index / 15.0f), 1.0f));
                }
            return im;
        };

        // --- The technique: opaque geometry first, then the smooth strokes blended. ---
        auto render_frame = [&] {
            target.bind();
            if (srgb) gl.Enable(GL_FRAMEBUFFER_SRGB);
            opaque.clear(scene);
            opaque.draw();
            if (color_index) return index_frame();
            draw_strokes([&] { use_shader ? shaded->draw() : drawer.draw(); }, false);
            if (srgb) gl.Disable(GL_FRAMEBUFFER_SRGB);
            return target.read_rgba();
        };
        // ------------------------------------------------------------------------------------

        Outcome out;
        out.technique = "smooth_lines";
        out.settings = {
            {"hint", hint},         {"blend", blend},
            {"reverse", reverse},   {"depth_mask", depth_mask},
            {"coverage", coverage}, {"coverage_used", use_shader ? "shader" : "driver"}};
        if (srgb) out.settings["srgb"] = true;
        if (color_index) out.settings["color_index"] = true;
        if (app.options().scene_file.empty() && app.options().builtin.empty())
            out.settings["layout"] = layout_name;
        out.frame_ms = app.time_frames([&] { out.image = render_frame(); });

        // The prediction: each primitive's exact own coverage as alpha, blended the same way
        // onto the GL's own triangles (emulated), and the two other models for comparison.
        const ref::Blend mode = add ? ref::Blend::Add : ref::Blend::Over;
        const Image base = app.predicted_aliased(*ctx, triangles);
        ref::CompositeOptions co{.reverse = reverse,
                                 .opaque_triangles = true,
                                 .base = &base,
                                 .threads = app.options().threads};
        ref::CompositeResult area = ref::render_composited(scene, mode, co);
        co.model = ref::LineModel::Beam;
        const Image beam = ref::render_composited(scene, mode, co).image;
        ref::ExactResult exact = ref::render_exact(scene, {.threads = app.options().threads});
        // --srgb: the framebuffer holds encode(linear composite); judge in the stored values.
        auto as_stored = [&](Image im) {
            if (srgb)
                for (std::size_t k = 0; k < im.rgba.size(); ++k)
                    if (k % 4 != 3) im.rgba[k] = float(srgb_encode(im.rgba[k]));
            return im;
        };
        const Image beam_stored = as_stored(beam);
        exact.image = as_stored(exact.image);
        out.reference = as_stored(area.image);
        out.edge_mask = area.edge_mask;
        out.reference_kind = std::string("composited-area-") + ref::blend_name(mode);

        const Judgement jd = app.judge(out);
        std::optional<Image> aliased;
        if (!app.options().aliased_out.empty()) aliased = app.aliased_image(*ctx, scene);

        nlohmann::json j = app.result_json(out, jd, scene, *ctx);
        const Comparison vs_beam = compare_images(out.image, beam_stored, &area.edge_mask);
        // The visible-area image's alpha is the scene's (1 here); GL's alpha channel blends
        // a x a + (1 - a) x dst like the composite: compare colours only.
        auto rgb_only = [](Image im) {
            for (std::size_t k = 3; k < im.rgba.size(); k += 4)
                im.rgba[k] = 0;
            return im;
        };
        const Comparison vs_exact =
            compare_images(rgb_only(out.image), rgb_only(exact.image), &exact.edge_mask);
        const Comparison model_gap =
            compare_images(rgb_only(out.reference), rgb_only(exact.image), &area.overlap_mask);
        std::size_t overlaps = 0;
        for (auto m : area.overlap_mask)
            overlaps += m;
        j["smooth"] = {
            {"driver_line_smooth_fractional", caps.line_smooth.fractional()},
            {"driver_point_smooth_fractional", caps.point_smooth.fractional()},
            {"smooth_line_width_range", {ranges.lines[0], ranges.lines[1]}},
            {"smooth_point_size_range", {ranges.points[0], ranges.points[1]}},
            {"sizes_clamped", ranges.clamped},
            {"edge_rmse_vs_beam", vs_beam.edge.rmse},
            {"edge_rmse_vs_exact", vs_exact.edge.rmse},
            {"crossing_pixels", overlaps},
            {"crossing_rmse", masked_rmse(out.image, area.image, area.overlap_mask)},
            {"composited_vs_exact_at_crossings", model_gap.edge.rmse},
        };
        // Gamma: roping, moire and wash-out of what a display shows, per display gamma (or,
        // for --srgb, the display decoding the sRGB values), against the ideal intensities
        // (the composite, read linearly).
        {
            const ref::CompositeOptions own{.opaque_triangles = true,
                                            .threads = app.options().threads};
            const std::vector<ref::Footprint> prints = ref::footprints(ws, scene, own);
            const std::vector<double> ideal = intensity(area.image, [](double v) { return v; });
            nlohmann::json g = nlohmann::json::object();
            auto measure = [&](const std::string& key, const std::function<double(double)>& f) {
                const glm::dvec4 bg = scene.background;
                const double shown_bg = (f(bg.r) + f(bg.g) + f(bg.b)) / 3;
                g[key] = to_json(display_measures(intensity(out.image, f), ideal, scene, ws, prints,
                                                  area, shown_bg, f));
            };
            if (srgb) {
                measure("srgb", [](double v) { return srgb_decode(v); });
            } else {
                for (double G : kDisplayGammas) {
                    char key[16];
                    std::snprintf(key, sizeof key, "%.1f", G);
                    measure(key, [G](double v) { return std::pow(v, kCrtGamma / G); });
                }
            }
            j["gamma"] = g;
        }
        // Colour index against the RGBA model: on line pixels over the background (where it
        // works, the book says) and over the triangles (where it does not).
        {
            const ref::CompositeOptions own{.opaque_triangles = true,
                                            .threads = app.options().threads};
            std::vector<std::uint8_t> over_bg(area.edge_mask.size(), 0), over_poly = over_bg;
            for (const ref::Footprint& f : ref::footprints(ws, scene, own))
                for (int y = f.y0; y < f.y0 + f.h; ++y)
                    for (int x = f.x0; x < f.x0 + f.w; ++x) {
                        if (!(f.at(x, y) > 0)) continue;
                        const std::size_t k = std::size_t(y) * scene.width + x;
                        // The base is stored in 8 bits: within 0.6/255 of the background.
                        const glm::dvec4 d =
                            glm::dvec4(base.at(x, y)) - glm::dvec4(scene.background);
                        const bool on_bg =
                            glm::all(glm::lessThan(glm::abs(d), glm::dvec4(0.6 / 255)));
                        (on_bg ? over_bg : over_poly)[k] = 1;
                    }
            j["lines_over_background_rmse"] =
                masked_rmse(rgb_only(out.image), rgb_only(out.reference), over_bg);
            j["lines_over_triangles_rmse"] =
                masked_rmse(rgb_only(out.image), rgb_only(out.reference), over_poly);
        }
        const double bound = use_shader ? kShaderEdgeRmseBound : kDriverEdgeRmseBound;
        const double interior_bound =
            use_shader ? kInteriorMaxAbsBound : kDriverInteriorMaxAbsBound;
        const bool pass =
            jd.reference.edge.rmse <= bound && jd.reference.interior.max_abs <= interior_bound;
        j["check"] = {{"edge_rmse", jd.reference.edge.rmse},
                      {"bound", bound},
                      {"interior_max_abs", jd.reference.interior.max_abs},
                      {"interior_bound", interior_bound},
                      {"pass", blocker.empty() && pass}};
        if (!blocker.empty()) j["check"]["unavailable"] = blocker;

        // Per primitive: drawn alone onto transparent black with the alpha channel taking the
        // fragment's alpha: the summed alpha over the colour's alpha is its summed coverage.
        if (line_sums) {
            const ref::CompositeOptions alone{.opaque_triangles = true,
                                              .threads = app.options().threads};
            const std::vector<ref::Footprint> prints = ref::footprints(ws, scene, alone);
            nlohmann::json per = nlohmann::json::array();
            for (std::size_t k = 0; k < stroke_sources.size(); ++k) {
                target.bind();
                gl.ClearColor(0, 0, 0, 0);
                gl.ClearDepth(1);
                gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
                if (use_shader) {
                    gl::SceneRenderer one(*ctx, stroke_scene({stroke_sources[k]}),
                                          gl::Shading::Coverage);
                    draw_strokes([&] { one.draw(); }, true);
                } else {
                    draw_strokes([&] { drawer.draw_one(k); }, true);
                }
                const Image im = target.read_rgba();
                const Primitive& p = scene.primitives[stroke_sources[k]];
                double gl_sum = 0;
                for (int y = 0; y < im.height; ++y)
                    for (int x = 0; x < im.width; ++x)
                        gl_sum += im.at(x, y).a;
                gl_sum /= p.color.a;
                double ideal = 0;
                for (const ref::Footprint& f : prints)
                    if (f.source == stroke_sources[k]) ideal = f.sum();
                const bool is_line = p.type == PrimitiveType::Line;
                const double drawn =
                    use_shader ? (is_line ? p.width : p.size) : double(strokes.strokes[k].size);
                per.push_back({{"index", stroke_sources[k]},
                               {"type", is_line ? "line" : "point"},
                               {"size", is_line ? p.width : p.size},
                               {"drawn_size", drawn},
                               {"gl_coverage", gl_sum},
                               {"ideal_area", ideal}});
            }
            j["per_primitive"] = per;
        }
        // The files are written once every GL step is done: a GL error above leaves none.
        {
            // --display-gamma G: the files hold v^(1/G), what the display's correction sends.
            // --ref-model: which model --ref-out and --diff-out show (the judgement stays the
            // area composite).
            Outcome shown = out;
            if (ref_model == "beam") shown.reference = beam_stored;
            if (ref_model == "exact") { // its alpha is the scene's, not blended: colour only
                shown.reference = exact.image;
                for (Image* im : {&shown.image, &shown.reference})
                    for (std::size_t k = 3; k < im->rgba.size(); k += 4)
                        im->rgba[k] = 1;
            }
            auto correct = [&](Image& im) {
                if (display_gamma == 1.0) return;
                for (std::size_t k = 0; k < im.rgba.size(); ++k)
                    if (k % 4 != 3) im.rgba[k] = std::pow(im.rgba[k], float(1 / display_gamma));
            };
            correct(shown.image);
            correct(shown.reference);
            if (aliased) correct(*aliased);
            app.write_outputs(shown, aliased);
        }
        if (app.options().json) {
            std::printf("%s\n", json_text(j).c_str());
        } else {
            app.print_result(out, jd, scene, *ctx);
            std::printf("  coverage %s; edge rmse vs beam model %.5f, vs visible area %.5f; at "
                        "%zu crossing pixels %.5f\n",
                        use_shader ? "shader" : "driver", vs_beam.edge.rmse, vs_exact.edge.rmse,
                        overlaps, double(j["smooth"]["crossing_rmse"]));
        }
        if (app.options().check && !pass) {
            if (jd.reference.edge.rmse > bound)
                std::fprintf(stderr,
                             "smooth_lines: edge rmse %.5f against render_composited exceeds "
                             "%.4f\n",
                             jd.reference.edge.rmse, bound);
            else
                std::fprintf(stderr,
                             "smooth_lines: a fully covered pixel is off by %.5f against "
                             "render_composited, more than %.5f\n",
                             jd.reference.interior.max_abs, interior_bound);
            return kExitFailure;
        }
        return kExitOk;
    });
}
