// The exact-coverage shader (gl/coverage_shader.h) against the reference's exact areas
// (reference/coverage.cpp through render_exact): many random triangles, wide-line rectangles
// and discs, slivers, sub-pixel shapes, vertices on pixel corners, near the far end of a
// 16384-pixel window and 1e5 from the object-space origin, each alone in its own tile, drawn
// through SceneRenderer's Shading::Coverage and summed by additive blending in a float target.
#include <catch2/catch.hpp>

#include "gl/context.h"
#include "gl/coverage_shader.h"
#include "gl/framebuffer.h"
#include "gl/functions.h"
#include "gl/scene_renderer.h"
#include "gl/shader.h"
#include "reference/reference.h"
#include "test_gl_common.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <iomanip>
#include <random>
#include <sstream>
#include <string>

using namespace aa;
using namespace aa::gl;
using aa::gl::test::make_context;

namespace {

constexpr int kTile = 16;      // each shape alone in a tile this many pixels wide
constexpr double kInner = 2.5; // shapes keep this far from the tile's sides (footprint 0.52)
constexpr double kSpan = kTile - 2 * kInner;

struct ShapeMaker {
    std::mt19937_64 rng{20261216};
    double uniform(double lo, double hi) { return std::uniform_real_distribution<>(lo, hi)(rng); }
    glm::dvec2 in_tile(glm::dvec2 o) {
        return o + glm::dvec2(kInner + uniform(0, kSpan), kInner + uniform(0, kSpan));
    }
    glm::dvec2 corner_in_tile(glm::dvec2 o) {
        return o + glm::dvec2(std::floor(kInner + uniform(0, kSpan)),
                              std::floor(kInner + uniform(0, kSpan)));
    }

    // Shape `kind` in the tile with lower-left corner o (window pixels).
    Primitive make(int kind, glm::dvec2 o) {
        Primitive p;
        auto tri = [&](glm::dvec2 a, glm::dvec2 b, glm::dvec2 c) {
            p.type = PrimitiveType::Triangle;
            p.vertices = {{a, 0}, {b, 0}, {c, 0}};
        };
        auto line = [&](glm::dvec2 a, glm::dvec2 b, double w) {
            p.type = PrimitiveType::Line;
            p.vertices = {{a, 0}, {b, 0}};
            p.width = w;
        };
        auto point = [&](glm::dvec2 c, double size) {
            p.type = PrimitiveType::Point;
            p.vertices = {{c, 0}};
            p.size = size;
        };
        const glm::dvec2 mid = o + glm::dvec2(kTile / 2.0);
        switch (kind) {
        case 0: // any triangle, either winding
            tri(in_tile(o), in_tile(o), in_tile(o));
            break;
        case 1: { // sliver: the third vertex 1e-3..0.2 px off the long side
            const glm::dvec2 a = in_tile(o), b = in_tile(o);
            const glm::dvec2 d = b - a;
            const glm::dvec2 n = glm::dvec2(-d.y, d.x) / std::max(glm::length(d), 1e-9);
            tri(a, b, a + uniform(0.1, 0.9) * d + n * std::pow(10.0, uniform(-3, -0.7)));
            break;
        }
        case 2: { // sub-pixel triangle
            const glm::dvec2 c =
                in_tile(o) * 0.0 + mid + glm::dvec2(uniform(-2, 2), uniform(-2, 2));
            auto near = [&] { return c + glm::dvec2(uniform(-0.4, 0.4), uniform(-0.4, 0.4)); };
            tri(near(), near(), near());
            break;
        }
        case 3: // vertices on pixel corners
            tri(corner_in_tile(o), corner_in_tile(o), corner_in_tile(o));
            break;
        case 4: { // axis-aligned right triangle on pixel corners: edges along pixel sides
            const glm::dvec2 a = corner_in_tile(o), b = corner_in_tile(o);
            tri(a, {b.x, a.y}, b);
            break;
        }
        case 5: // rectangle of a wide line
            line(in_tile(o), in_tile(o), uniform(0.1, 4.0));
            break;
        case 6: // thin line between pixel corners, or along a pixel row
            if (uniform(0, 1) < 0.5) {
                line(corner_in_tile(o), corner_in_tile(o), uniform(0.05, 0.5));
            } else {
                const glm::dvec2 a = corner_in_tile(o);
                const double end = std::min(a.x + uniform(2, 8), o.x + kTile - kInner);
                line(a + glm::dvec2(0, 0.5), glm::dvec2(end, a.y + 0.5), 1.0);
            }
            break;
        case 7: // disc
            point(mid + glm::dvec2(uniform(-1.5, 1.5), uniform(-1.5, 1.5)), uniform(0.2, 9.0));
            break;
        case 8: // disc centred on a pixel corner or a pixel centre
            point(glm::floor(mid) + glm::dvec2(uniform(0, 1) < 0.5 ? 0.0 : 0.5),
                  std::round(uniform(1, 9)));
            break;
        default: // sub-pixel disc
            point(mid + glm::dvec2(uniform(-1, 1), uniform(-1, 1)), uniform(0.05, 1.0));
            break;
        }
        return p;
    }
};
constexpr int kKinds = 10;

struct Result {
    double max_error = 0;
    double max_error_triangles = 0; // tiles of kinds 0-4
    int covered = 0;                // pixels of exact coverage > 0
    int driver_dropped = 0;         // pixels driver_dropped() excuses (softpipe), not in the maxima
};

// Renders `scene` with coverage shading, additive, into a float target, and compares with
// render_exact pixel by pixel (the shapes never share a pixel, so the image is the coverage).
// `scene` drawn with each of `shadings` in turn, additively (dst += coverage: the shader's
// area, summed) into one cleared float target: the image after each draw.
std::vector<Image> additive_coverage(const Scene& scene, std::initializer_list<Shading> shadings) {
    auto ctx = make_context(8, 8);
    Framebuffer target(*ctx, {.width = scene.width,
                              .height = scene.height,
                              .color = ColorFormat::RGBA32F,
                              .depth = false});
    target.bind();
    const Functions& gl = ctx->gl();
    gl.ClearColor(0, 0, 0, 0);
    gl.Clear(GL_COLOR_BUFFER_BIT);
    gl.Disable(GL_DEPTH_TEST);
    gl.Enable(GL_BLEND);
    gl.BlendFunc(GL_SRC_ALPHA, GL_ONE);
    std::vector<Image> after;
    for (Shading shading : shadings) {
        SceneRenderer renderer(*ctx, scene, shading);
        renderer.draw();
        ctx->check();
        after.push_back(target.read_rgba());
    }
    return after;
}

// ---- The shared-edge rule, and softpipe ----
// GL (4.6 core, 14.6.1) requires that of two triangles on either side of a common edge with
// identical endpoints, exactly one produces a fragment whose centre lies on that edge. The
// footprint strip's triangles (aa_emit_polygon_footprint) share their diagonals that way, and
// with vertices on pixel corners a diagonal between opposite square corners, v_a + h(-1, 1)
// to v_b + h(1, -1), has its midpoint (v_a + v_b) / 2 on a pixel centre whenever the vertices'
// coordinates sum to odd numbers. softpipe (Mesa 22.3) breaks the rule there: its scanline
// rasteriser evaluates an edge in float, restarting the major edge at the middle vertex
// (sx += lines * dxdy), so the two triangles compute the same edge's x at a row differently
// and both can leave the centre out. llvmpipe's fixed-point edge functions obey it. Measured
// with the smallest draw, shared_edge_fragments(): 0 fragments on softpipe, 1 on llvmpipe.

// The two triangles of the footprint strip of the triangle (377, 173), (374, 164), (376, 169)
// (a kind-3 tile of tiled_scene) either side of its diagonal from (377, 173) + h(-1, 1) to
// (374, 164) + h(1, -1), h = kFootprintHalfSide (all exact in float: multiples of 1/64), drawn
// flat and additively into a 1024 x 256 float target: the fragments at pixel 375,168, whose
// centre is that diagonal's midpoint. GL's rule: 1.
int shared_edge_fragments() {
    constexpr int kWidth = 1024, kHeight = 256;
    auto ctx = make_context(8, 8);
    Framebuffer target(
        *ctx, {.width = kWidth, .height = kHeight, .color = ColorFormat::RGBA32F, .depth = false});
    target.bind();
    const Functions& gl = ctx->gl();
    gl.Viewport(0, 0, kWidth, kHeight);
    const char* attributes[] = {"pos"};
    Program program(*ctx,
                    {"#version 330\nin vec2 pos;\nvoid main() { gl_Position = vec4(pos / "
                     "vec2(1024.0, 256.0) * 2.0 - 1.0, 0.0, 1.0); }\n",
                     "", "#version 330\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n"},
                    attributes, 1);
    const float h = float(coverage::kFootprintHalfSide);
    const float a[2] = {377 - h, 173 + h}, b[2] = {374 + h, 164 - h}; // the diagonal
    const float c[2] = {376 + h, 169 - h}, d[2] = {374 - h, 164 + h}; // right, left of it
    const float data[12] = {c[0], c[1], a[0], a[1], b[0], b[1], a[0], a[1], b[0], b[1], d[0], d[1]};
    GLuint vao = 0, vbo = 0;
    gl.GenVertexArrays(1, &vao);
    gl.GenBuffers(1, &vbo);
    gl.BindVertexArray(vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, vbo);
    gl.BufferData(GL_ARRAY_BUFFER, sizeof data, data, GL_STATIC_DRAW);
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
    gl.ClearColor(0, 0, 0, 0);
    gl.Clear(GL_COLOR_BUFFER_BIT);
    gl.Disable(GL_DEPTH_TEST);
    gl.Enable(GL_BLEND);
    gl.BlendFunc(GL_ONE, GL_ONE);
    program.use();
    gl.DrawArrays(GL_TRIANGLES, 0, 6);
    ctx->check();
    const int n = int(target.read_rgba().at(375, 168).r);
    gl.DeleteBuffers(1, &vbo);
    gl.DeleteVertexArrays(1, &vao);
    return n;
}

// True when the driver drops centres on shared edges (softpipe), measured once.
bool drops_shared_edge_centres() {
    static const bool drops = shared_edge_fragments() == 0;
    return drops;
}

// True when the centre of pixel (x, y) lies within 1e-3 px of a diagonal shared by two
// triangles of the footprint strip coverage_shader.cpp emits for triangle p (Part::Whole, and
// Part::Band for a triangle without interior: the same strip), redone in double. 1e-3 px: over
// the float rounding of the window positions (6.1e-5 px at 1024) and of softpipe's edges; a
// pixel missed for another reason is not within it but inside a triangle of the strip.
// `origin`: the object-space point at window (0, 0).
bool on_footprint_diagonal(const Primitive& p, glm::dvec2 origin, int x, int y) {
    if (p.type != PrimitiveType::Triangle) return false;
    glm::dvec2 w[3];
    for (int k = 0; k < 3; ++k)
        w[k] = glm::dvec2(p.vertices[std::size_t(k)]) - origin;
    const glm::dvec2 e1 = w[1] - w[0], e2 = w[2] - w[0];
    if (e1.x * e2.y - e1.y * e2.x < 0) std::swap(w[0], w[2]); // counter-clockwise, as the shader
    auto quadrant = [](glm::dvec2 n) {
        if (n.x > 0 && n.y >= 0) return 0;
        if (n.x <= 0 && n.y > 0) return 1;
        if (n.x < 0 && n.y <= 0) return 2;
        return 3;
    };
    auto corner = [](int q) { return glm::dvec2(q == 0 || q == 3 ? 1 : -1, q < 2 ? 1 : -1); };
    std::vector<glm::dvec2> hull;
    for (int k = 0; k < 3; ++k) {
        const glm::dvec2 d_in = w[k] - w[(k + 2) % 3], d_out = w[(k + 1) % 3] - w[k];
        const int q_in = quadrant({d_in.y, -d_in.x}), q_out = quadrant({d_out.y, -d_out.x});
        int steps = (q_out - q_in + 4) % 4;
        if (steps == 3) steps = 0;
        for (int s = 0; s <= steps; ++s)
            hull.push_back(w[k] + coverage::kFootprintHalfSide * corner((q_in + s) % 4));
    }
    std::vector<glm::dvec2> strip{hull[0]}; // 0, 1, m-1, 2, m-2, ...
    for (int lo = 1, hi = int(hull.size()) - 1, k = 1; lo <= hi; ++k)
        strip.push_back(hull[std::size_t(k % 2 == 1 ? lo++ : hi--)]);
    const glm::dvec2 centre(x + 0.5, y + 0.5);
    for (std::size_t k = 1; k + 2 < strip.size(); ++k) { // shared: strip[k] - strip[k + 1]
        const glm::dvec2 a = strip[k], d = strip[k + 1] - a, r = centre - a;
        const double t = glm::dot(r, d) / glm::dot(d, d);
        if (t > 0 && t < 1 && glm::length(r - t * d) <= 1e-3) return true;
    }
    return false;
}

// "(x, y) (x, y) ...": a primitive's vertices, for a failure message.
std::string vertex_list(const Primitive& p) {
    std::ostringstream out;
    out << std::setprecision(17);
    for (const auto& v : p.vertices)
        out << "(" << v.x << ", " << v.y << ") ";
    return out.str();
}

// The object-space point at window (0, 0) of a tiled_scene (its ortho view's lower-left).
glm::dvec2 window_origin(const Scene& scene) {
    return {scene.projection.left, scene.projection.bottom};
}

// A pixel with no coverage at all where the exact area is positive, whose centre lies on a
// shared diagonal of its triangle's footprint strip, on a driver that breaks GL's shared-edge
// rule (softpipe): the driver's miss, not the shader's. Everywhere else the test is as strict.
bool driver_dropped(const Scene& scene, std::size_t tile, int x, int y, float got, float want) {
    return got == 0 && want > 0 && tile < scene.primitives.size() &&
           on_footprint_diagonal(scene.primitives[tile], window_origin(scene), x, y) &&
           drops_shared_edge_centres();
}

Result compare(const Scene& scene, const std::vector<int>& kind_of_tile, int tiles_x) {
    const Image got = additive_coverage(scene, {Shading::Coverage})[0];
    const Image want = ref::render_exact(scene).image;
    Result r;
    for (int y = 0; y < scene.height; ++y)
        for (int x = 0; x < scene.width; ++x) {
            const double e = std::abs(double(got.at(x, y).r) - double(want.at(x, y).r));
            const int tile = (y / kTile) * tiles_x + x / kTile;
            r.covered += want.at(x, y).r > 0;
            if (e > 0.01 &&
                driver_dropped(scene, std::size_t(tile), x, y, got.at(x, y).r, want.at(x, y).r)) {
                ++r.driver_dropped;
                continue;
            }
            r.max_error = std::max(r.max_error, e);
            if (tile < int(kind_of_tile.size()) && kind_of_tile[tile] <= 4)
                r.max_error_triangles = std::max(r.max_error_triangles, e);
            if (e > 0.01) {
                const Primitive& p = scene.primitives[std::size_t(tile)];
                INFO(std::setprecision(17)
                     << "pixel " << x << "," << y << " kind " << kind_of_tile[tile] << " got "
                     << got.at(x, y).r << " want " << want.at(x, y).r << "; primitive "
                     << vertex_list(p) << " size " << p.size << " width " << p.width);
                CHECK(e <= 0.01);
            }
        }
    return r;
}

// depth_reach > 0: each vertex gets a random z in [-depth_reach, depth_reach] (the view is
// -1..1), so triangles and lines are clipped by the near and far planes (a triangle becomes
// up to a pentagon) and points beyond them are culled, in the geometry stage as in the reference.
Scene tiled_scene(int width, int height, double object_offset, std::vector<int>& kinds,
                  double depth_reach = 0.0) {
    Scene s;
    s.width = width, s.height = height;
    // Object space is window space moved by object_offset (recentred by SceneRenderer).
    s.projection = {Projection::Kind::Ortho,
                    object_offset,
                    object_offset + width,
                    object_offset,
                    object_offset + height,
                    -1,
                    1};
    s.background = {0, 0, 0, 1};
    ShapeMaker maker;
    const int tx = width / kTile, ty = height / kTile;
    for (int j = 0; j < ty; ++j)
        for (int i = 0; i < tx; ++i) {
            const int kind = int(kinds.size()) % kKinds;
            kinds.push_back(kind);
            Primitive p = maker.make(kind, glm::dvec2(i * kTile, j * kTile));
            for (auto& v : p.vertices)
                v += glm::dvec3(object_offset, object_offset,
                                depth_reach > 0 ? maker.uniform(-depth_reach, depth_reach) : 0.0);
            s.primitives.push_back(p);
        }
    return s;
}

} // namespace

TEST_CASE("the coverage shader's areas are the exact areas", "[gl][coverage]") {
    // 1024 px: shapes near the origin, and 1e5 px away from it in object space;
    // 16384 x 32: shapes out to x = 16384, where a float window position is good to 1e-3 px.
    struct Case {
        int width, height;
        double offset, bound_triangles, bound_all;
        double depth_reach = 0.0;
    };
    // The error is that of the float window positions: half an ulp is 6.1e-5 px at 1024 and
    // 9.8e-4 px at 16384, and an edge moved by d changes a pixel's area by up to d. Measured
    // (llvmpipe, osmesa and egl alike), max |shader - exact| per pixel: 1024 px 4.8e-5
    // (polygons), 6.4e-5 (with discs up to 9 px across), the same 1e5 px from the origin and
    // with near/far clipping; 16384 px 1.07e-3 (polygons), 1.65e-3 (all). Bounds about 2x
    // those. A missed pixel or a wrong formula errs by more than 0.01 and fails per pixel.
    const Case c =
        GENERATE(Case{1024, 256, 0.0, 1e-4, 1.5e-4}, Case{1024, 256, 1e5, 1e-4, 1.5e-4},
                 Case{1024, 256, 0.0, 1e-4, 1.5e-4, 3.0}, Case{16384, 32, 0.0, 2.5e-3, 3.5e-3});
    INFO("window " << c.width << "x" << c.height << ", object offset " << c.offset
                   << ", depth reach " << c.depth_reach);
    std::vector<int> kinds;
    const Scene scene = tiled_scene(c.width, c.height, c.offset, kinds, c.depth_reach);
    const Result r = compare(scene, kinds, c.width / kTile);
    WARN("max error: triangles " << r.max_error_triangles << ", all " << r.max_error << " over "
                                 << r.covered << " covered pixels; " << r.driver_dropped
                                 << " dropped by the driver on shared footprint edges");
    // The driver's misses are rare coincidences (a centre exactly on a diagonal): measured 1
    // pixel of 16405 on softpipe. More than 0.1% would be a different fault.
    CHECK(r.driver_dropped <= r.covered / 1000);
    CHECK(r.covered > int(kinds.size())); // the shapes are there
    CHECK(r.max_error_triangles <= c.bound_triangles);
    CHECK(r.max_error <= c.bound_all);
}

TEST_CASE("interior and band partition the footprint", "[gl][coverage]") {
    // Drawn additively, the flat interiors (coverage 1) and the bands (exact coverage) must
    // give the exact areas as the whole footprint does: a pixel in both would count twice, a
    // pixel in neither would lose its coverage. Bounds as the whole-footprint case (1024 px).
    std::vector<int> kinds;
    const Scene scene = tiled_scene(1024, 256, 0.0, kinds);
    const std::vector<Image> after =
        additive_coverage(scene, {Shading::CoverageInterior, Shading::CoverageBand});
    const Image &inner = after[0], &got = after[1];
    const Image want = ref::render_exact(scene).image;
    double worst = 0;
    int interior_pixels = 0;
    int dropped = 0;
    for (int y = 0; y < scene.height; ++y)
        for (int x = 0; x < scene.width; ++x) {
            const std::size_t tile = std::size_t((y / kTile) * (scene.width / kTile) + x / kTile);
            const double e = std::abs(double(got.at(x, y).r) - want.at(x, y).r);
            if (e > 0.01 && inner.at(x, y).r == 0 &&
                driver_dropped(scene, tile, x, y, got.at(x, y).r, want.at(x, y).r)) {
                ++dropped; // softpipe's shared-edge miss in a band drawn as the whole strip
                continue;
            }
            worst = std::max(worst, e);
            if (inner.at(x, y).r > 0) {
                ++interior_pixels;
                INFO("interior pixel " << x << "," << y << " has exact coverage "
                                       << want.at(x, y).r);
                REQUIRE(want.at(x, y).r == Approx(1.0).margin(1e-6)); // wholly covered
            }
        }
    WARN(dropped << " pixels dropped by the driver on shared footprint edges");
    CHECK(dropped <= 3); // as the first test case: measured 1 on softpipe, 0 on llvmpipe
    CHECK(worst <= 1.5e-4);
    CHECK(interior_pixels > 500); // the split happens (the random triangles have interiors)
}

TEST_CASE("the shared-edge rule on a footprint diagonal through a pixel centre", "[gl][coverage]") {
    // GL: exactly one fragment (shared_edge_fragments). llvmpipe obeys; softpipe produces none
    // (its float scanline edges, see above), the quirk the tests above excuse, and never two
    // (which would double a pixel's coverage: nothing could excuse that).
    auto ctx = make_context(8, 8);
    const int n = shared_edge_fragments();
    INFO("renderer " << ctx->renderer() << ": " << n << " fragments");
    CHECK(n <= 1);
    if (ctx->is_llvmpipe())
        CHECK(n == 1);
    else if (n == 0)
        WARN(ctx->renderer() << " breaks GL's shared-edge rule: tolerated on footprint diagonals");
}
