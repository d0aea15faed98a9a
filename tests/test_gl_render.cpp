// SceneRenderer: row order, the ideal line rectangle and disc, per-sample discs under MSAA,
// far-from-origin precision, motion, depth and painter's order.
#include <catch2/catch.hpp>

#include "gl/context.h"
#include "gl/framebuffer.h"
#include "gl/functions.h"
#include "gl/scene_renderer.h"
#include "test_gl_common.h"

#include <cmath>
#include <functional>

using namespace aa;
using namespace aa::gl;
using aa::gl::test::make_context;

namespace {

// An ortho scene in window pixels: object (x, y) = window (x, y).
Scene pixel_scene(int w, int h) {
    Scene s;
    s.width = w, s.height = h;
    s.projection = {Projection::Kind::Ortho, 0, double(w), 0, double(h), -1, 1};
    s.background = {0, 0, 0, 1};
    return s;
}

Primitive tri(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c, glm::dvec4 color = glm::dvec4(1)) {
    Primitive p;
    p.vertices = {{a, 0}, {b, 0}, {c, 0}};
    p.color = color;
    return p;
}

Primitive line(glm::dvec2 a, glm::dvec2 b, double width) {
    Primitive p;
    p.type = PrimitiveType::Line;
    p.vertices = {{a, 0}, {b, 0}};
    p.width = width;
    return p;
}

Primitive disc(glm::dvec2 c, double size) {
    Primitive p;
    p.type = PrimitiveType::Point;
    p.vertices = {{c, 0}};
    p.size = size;
    return p;
}

// Where the ideal primitive's boundary is nearer than this to a sample, the GL result may
// legitimately go either way: such samples are not checked. Analysis: the rasterizer snaps
// vertices to 1/2^GL_SUBPIXEL_BITS = 1/256 px (8 bits on llvmpipe and NVIDIA), moving each
// coordinate by up to 1/512 and an edge by up to sqrt(2)/512 = 0.0028 px; the disc's
// interpolated offset inherits the same error; float32 adds about 1e-5 px at these sizes.
constexpr double kBoundaryMargin = 1.0 / 256;

// Signed distance-like test for the ideal line rectangle: > 0 inside, < 0 outside, |v| = the
// distance to the nearest side (in pixels).
double inside_line(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b, double width) {
    const glm::dvec2 d = b - a;
    const double len = glm::length(d);
    const glm::dvec2 u = d / len;
    const double along = glm::dot(p - a, u);
    const double across = std::abs(u.x * (p.y - a.y) - u.y * (p.x - a.x));
    return std::min({along, len - along, width / 2 - across});
}

double inside_disc(glm::dvec2 p, glm::dvec2 c, double size) {
    return size / 2 - glm::length(p - c);
}

// Renders `scene` single-sampled into the default framebuffer and checks every pixel centre
// against `inside` (> margin: white, < -margin: black).
void check_centres(Context& ctx, const Scene& scene,
                   const std::function<double(glm::dvec2)>& inside) {
    SceneRenderer r(ctx, scene);
    ctx.bind_default_framebuffer();
    r.clear();
    r.draw();
    Image img = read_rgba(ctx, 0, 0, scene.width, scene.height, ColorFormat::RGBA8);
    int checked_in = 0, checked_out = 0;
    for (int y = 0; y < scene.height; ++y)
        for (int x = 0; x < scene.width; ++x) {
            const double v = inside({x + 0.5, y + 0.5});
            if (std::abs(v) < kBoundaryMargin) continue;
            INFO("pixel " << x << ", " << y << " inside-distance " << v);
            REQUIRE(img.at(x, y).r == (v > 0 ? 1.f : 0.f));
            (v > 0 ? checked_in : checked_out)++;
        }
    CHECK(checked_in > 10);
    CHECK(checked_out > 10);
}

// Renders into a multisampled FBO and checks each pixel's resolved value against the fraction
// of the QUERIED sample positions inside the ideal primitive.
void check_samples(Context& ctx, const Scene& scene,
                   const std::function<double(glm::dvec2)>& inside) {
    if (max_samples(ctx) < 4) {
        WARN("no 4x multisampling: per-sample check skipped");
        return;
    }
    SceneRenderer r(ctx, scene);
    Framebuffer fb(ctx, {.width = scene.width,
                         .height = scene.height,
                         .samples = 4,
                         .color = ColorFormat::RGBA8,
                         .depth = true});
    const auto positions = sample_positions(fb);
    r.clear();
    r.draw();
    Image img = fb.read_rgba();
    int partial_checked = 0;
    for (int y = 0; y < scene.height; ++y)
        for (int x = 0; x < scene.width; ++x) {
            int in = 0;
            bool ambiguous = false;
            for (auto s : positions) {
                const double v = inside({x + s.x, y + s.y});
                ambiguous |= std::abs(v) < kBoundaryMargin;
                in += v > 0;
            }
            if (ambiguous) continue;
            const double expected = double(in) / double(positions.size());
            INFO("pixel " << x << ", " << y << ": " << in << " of " << positions.size());
            // The resolve averages 8-bit samples and rounds once more: within 1/255 (analysis).
            REQUIRE(std::abs(img.at(x, y).r - expected) <= 1.0 / 255 + 1e-6);
            partial_checked += in > 0 && in < int(positions.size());
        }
    CHECK(partial_checked > 5); // the edges were really tested
}

} // namespace

TEST_CASE("a triangle in the bottom-left of the window is bottom-left in the Image", "[gl]") {
    auto ctx = make_context(32, 24); // not square: a transposition would show
    Scene s = pixel_scene(32, 24);
    s.primitives = {tri({0, 0}, {8, 0}, {0, 8}, {1, 0, 0, 1})};
    SceneRenderer r(*ctx, s);
    auto check = [](const Image& img) {
        CHECK(img.at(1, 1) == glm::vec4(1, 0, 0, 1));
        CHECK(img.at(1, 22) == glm::vec4(0, 0, 0, 1)); // top-left: background
        CHECK(img.at(30, 1) == glm::vec4(0, 0, 0, 1)); // bottom-right: background
    };
    SECTION("default framebuffer") {
        ctx->bind_default_framebuffer();
        r.clear();
        r.draw();
        check(read_rgba(*ctx, 0, 0, 32, 24, ColorFormat::RGBA8));
    }
    SECTION("FBO") {
        Framebuffer fb(*ctx, {32, 24});
        fb.bind();
        r.clear();
        r.draw();
        check(fb.read_rgba());
    }
}

TEST_CASE("a line is the ideal w-pixel rectangle between its endpoints", "[gl]") {
    auto ctx = make_context(32, 32);
    Scene s = pixel_scene(32, 32);
    SECTION("axis-aligned, 3.2 px") {
        s.primitives = {line({4.2, 10.0}, {27.8, 10.0}, 3.2)};
        check_centres(*ctx, s, [](glm::dvec2 p) {
            return inside_line(p, {4.2, 10.0}, {27.8, 10.0}, 3.2);
        });
    }
    SECTION("slanted, 3.4 px, single-sampled and 4x") {
        const glm::dvec2 a{5.3, 4.1}, b{26.2, 19.7};
        s.primitives = {line(a, b, 3.4)};
        auto inside = [&](glm::dvec2 p) { return inside_line(p, a, b, 3.4); };
        check_centres(*ctx, s, inside);
        check_samples(*ctx, s, inside);
    }
    SECTION("thin, 0.7 px, 4x") {
        const glm::dvec2 a{2.7, 3.9}, b{29.1, 27.4};
        s.primitives = {line(a, b, 0.7)};
        check_samples(*ctx, s, [&](glm::dvec2 p) { return inside_line(p, a, b, 0.7); });
    }
}

TEST_CASE("a point is the ideal disc of its diameter", "[gl]") {
    auto ctx = make_context(32, 32);
    Scene s = pixel_scene(32, 32);
    const glm::dvec2 c{16.3, 15.6};
    SECTION("9 px, single-sampled: pixel centres") {
        s.primitives = {disc(c, 9.0)};
        check_centres(*ctx, s, [&](glm::dvec2 p) { return inside_disc(p, c, 9.0); });
    }
    SECTION("5.5 px, 4x: evaluated per sample") {
        s.primitives = {disc(c, 5.5)};
        check_samples(*ctx, s, [&](glm::dvec2 p) { return inside_disc(p, c, 5.5); });
    }
}

TEST_CASE("scenes far from the origin render like the same scene at the origin", "[gl]") {
    auto ctx = make_context(32, 32);
    auto make = [](glm::dvec3 offset) {
        Scene s = pixel_scene(32, 32);
        s.projection.left += offset.x, s.projection.right += offset.x;
        s.projection.bottom += offset.y, s.projection.top += offset.y;
        Primitive t = tri({3.3, 2.1}, {28.7, 9.4}, {11.2, 29.6}, {1, 0, 0, 1});
        Primitive l = line({2.2, 25.3}, {29.6, 17.1}, 1.7);
        Primitive d = disc({22.4, 22.7}, 6.3);
        for (Primitive* p : {&t, &l, &d})
            for (auto& v : p->vertices)
                v += offset;
        s.primitives = {t, l, d};
        return s;
    };
    auto render = [&](const Scene& s) {
        SceneRenderer r(*ctx, s);
        ctx->bind_default_framebuffer();
        r.clear();
        r.draw();
        return read_rgba(*ctx, 0, 0, 32, 32, ColorFormat::RGBA8);
    };
    const Image at_origin = render(make({0, 0, 0}));
    // float32 spacing at 1e7 is 1 unit = 1 pixel here: without recentring nothing would match.
    for (glm::dvec3 offset : {glm::dvec3(1e5, -2e5, 0), glm::dvec3(1e7, -3e6, 0)}) {
        const Image far = render(make(offset));
        int differ = 0;
        for (std::size_t i = 0; i < far.rgba.size(); ++i)
            differ += far.rgba[i] != at_origin.rgba[i];
        INFO("offset " << offset.x << ", " << offset.y);
        CHECK(differ == 0);
    }
}

TEST_CASE("motion moves vertices by time * motion_translate", "[gl]") {
    auto ctx = make_context(32, 16);
    Scene s = pixel_scene(32, 16);
    Primitive p = tri({1, 1}, {9, 1}, {1, 9});
    p.motion_translate = {16, 0, 0};
    s.primitives = {p};
    SceneRenderer r(*ctx, s);
    ctx->bind_default_framebuffer();
    auto at = [&](double t) {
        r.clear();
        r.draw(s.projection.matrix(), t);
        return read_rgba(*ctx, 0, 0, 32, 16, ColorFormat::RGBA8);
    };
    const Image t0 = at(0.0), t1 = at(1.0), half = at(0.5);
    CHECK(t0.at(2, 2).r == 1.f);
    CHECK(t0.at(18, 2).r == 0.f);
    CHECK(t1.at(2, 2).r == 0.f);
    CHECK(t1.at(18, 2).r == 1.f);
    CHECK(half.at(10, 2).r == 1.f);
    CHECK(half.at(2, 2).r == 0.f);
}

TEST_CASE("painter's order, or the depth test when the scene asks", "[gl]") {
    auto ctx = make_context(16, 16);
    Scene s = pixel_scene(16, 16);
    // glOrtho(near -1, far 1): eye z = +0.5 is nearer than z = -0.5.
    Primitive near_red = tri({0, 0}, {16, 0}, {0, 16}, {1, 0, 0, 1});
    for (auto& v : near_red.vertices)
        v.z = 0.5;
    Primitive far_green = tri({0, 0}, {16, 0}, {0, 16}, {0, 1, 0, 1});
    for (auto& v : far_green.vertices)
        v.z = -0.5;
    s.primitives = {near_red, far_green};
    auto pixel = [&](bool depth) {
        s.depth_test = depth;
        SceneRenderer r(*ctx, s);
        ctx->bind_default_framebuffer();
        r.clear();
        r.draw();
        return read_rgba(*ctx, 0, 0, 16, 16, ColorFormat::RGBA8).at(3, 3);
    };
    CHECK(pixel(false) == glm::vec4(0, 1, 0, 1)); // later wins
    CHECK(pixel(true) == glm::vec4(1, 0, 0, 1));  // nearer wins
    // The renderer restores the caller's depth-test state.
    CHECK(ctx->gl().IsEnabled(GL_DEPTH_TEST) == GL_FALSE);
}

TEST_CASE("mixed primitive types keep file order", "[gl]") {
    auto ctx = make_context(16, 16);
    Scene s = pixel_scene(16, 16);
    Primitive base = tri({0, 0}, {16, 0}, {0, 16}, {1, 0, 0, 1});
    Primitive l = line({0, 4.0}, {16, 4.0}, 2.0);
    l.color = {0, 1, 0, 1};
    Primitive top = tri({0, 0}, {8, 0}, {0, 8}, {0, 0, 1, 1});
    s.primitives = {base, l, top};
    SceneRenderer r(*ctx, s);
    ctx->bind_default_framebuffer();
    r.clear();
    r.draw();
    Image img = read_rgba(*ctx, 0, 0, 16, 16, ColorFormat::RGBA8);
    CHECK(img.at(10, 4) == glm::vec4(0, 1, 0, 1)); // line over the first triangle
    CHECK(img.at(2, 4) == glm::vec4(0, 0, 1, 1));  // last triangle over the line
    CHECK(img.at(9, 1) == glm::vec4(1, 0, 0, 1));
}

TEST_CASE("a line crossing the near plane is clipped there, not mirrored", "[gl]") {
    auto ctx = make_context(32, 32);
    Scene s = pixel_scene(32, 32);
    s.projection = {Projection::Kind::Frustum, -1, 1, -1, 1, 1, 10};
    // p1 lies behind the eye (w < 0): without clipping, the divide would throw the far end
    // across the screen. Clipped, the line ends where it meets z = -near.
    const glm::dvec3 p0{0.5, -0.5, -2.0}, p1{-3.0, 3.0, 1.0};
    const double t = (-1.0 - p0.z) / (p1.z - p0.z);
    const glm::dvec3 on_near = p0 + t * (p1 - p0);
    auto render = [&](glm::dvec3 end) {
        Primitive l;
        l.type = PrimitiveType::Line;
        l.vertices = {p0, end};
        l.width = 2.0;
        s.primitives = {l};
        SceneRenderer r(*ctx, s);
        ctx->bind_default_framebuffer();
        r.clear();
        r.draw();
        return read_rgba(*ctx, 0, 0, 32, 32, ColorFormat::RGBA8);
    };
    const Image crossing = render(p1), ending = render(on_near);
    int differ = 0, covered = 0;
    for (std::size_t i = 0; i < crossing.rgba.size(); i += 4) {
        differ += crossing.rgba[i] != ending.rgba[i];
        covered += ending.rgba[i] > 0.f;
    }
    CHECK(covered > 20);
    // The clipped endpoint is computed in float in the shader: a pixel or two at the very end
    // may flip (analysis: float error ~1e-6 of a 32 px line).
    CHECK(differ <= 2);
}
