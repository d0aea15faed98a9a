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
#include "reference/reference.h"
#include "test_gl_common.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <iomanip>
#include <random>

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

Result compare(const Scene& scene, const std::vector<int>& kind_of_tile, int tiles_x) {
    const Image got = additive_coverage(scene, {Shading::Coverage})[0];
    const Image want = ref::render_exact(scene).image;
    Result r;
    for (int y = 0; y < scene.height; ++y)
        for (int x = 0; x < scene.width; ++x) {
            const double e = std::abs(double(got.at(x, y).r) - double(want.at(x, y).r));
            r.max_error = std::max(r.max_error, e);
            const int tile = (y / kTile) * tiles_x + x / kTile;
            if (tile < int(kind_of_tile.size()) && kind_of_tile[tile] <= 4)
                r.max_error_triangles = std::max(r.max_error_triangles, e);
            r.covered += want.at(x, y).r > 0;
            if (e > 0.01) {
                const Primitive& p = scene.primitives[std::size_t(tile)];
                INFO(std::setprecision(17)
                     << "pixel " << x << "," << y << " kind " << kind_of_tile[tile] << " got "
                     << got.at(x, y).r << " want " << want.at(x, y).r << "; primitive vertex 0 "
                     << p.vertices[0].x << "," << p.vertices[0].y << " size " << p.size << " width "
                     << p.width);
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
                                 << r.covered << " covered pixels");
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
    for (int y = 0; y < scene.height; ++y)
        for (int x = 0; x < scene.width; ++x) {
            worst = std::max(worst, std::abs(double(got.at(x, y).r) - want.at(x, y).r));
            if (inner.at(x, y).r > 0) {
                ++interior_pixels;
                INFO("interior pixel " << x << "," << y << " has exact coverage "
                                       << want.at(x, y).r);
                REQUIRE(want.at(x, y).r == Approx(1.0).margin(1e-6)); // wholly covered
            }
        }
    CHECK(worst <= 1.5e-4);
    CHECK(interior_pixels > 500); // the split happens (the random triangles have interiors)
}
