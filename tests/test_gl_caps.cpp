// SceneRenderer's line caps (Primitive::caps) against the reference: square caps as the longer
// rectangle, round caps as the union of the rectangle and the end discs (per sample under
// MSAA, with the union's depth under the depth test), and coverage shading's square caps
// against the exact areas. Registered once per backend (tests/gl_caps.cmake).
#include <catch2/catch.hpp>

#include "core/errors.h"
#include "gl/caps.h"
#include "gl/context.h"
#include "gl/framebuffer.h"
#include "gl/functions.h"
#include "gl/scene_renderer.h"
#include "reference/composite.h"
#include "reference/reference.h"
#include "scene/build.h"
#include "test_gl_common.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>

using namespace aa;
using namespace aa::gl;
using aa::gl::test::make_context;

namespace {

// Samples nearer than this to the ideal boundary may go either way (test_gl_render.cpp's
// kBoundaryMargin: 1/256 px vertex snapping, float positions).
constexpr double kBoundaryMargin = 1.0 / 256;

Scene pixel_scene(int w, int h) {
    return build::pixel_scene("scene", w, h, {0, 0, 0, 1});
}

Primitive capped(glm::dvec2 a, glm::dvec2 b, double width, LineCap caps,
                 glm::dvec4 color = glm::dvec4(1)) {
    return build::line({a, 0}, {b, 0}, width, color, caps);
}

// Signed distance-like: > 0 inside, |v| the distance to the boundary (pixels).
double inside_capped(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b, double width, LineCap caps) {
    const double len = glm::length(b - a), r = width / 2;
    const glm::dvec2 u = (b - a) / len;
    const double s = glm::dot(p - a, u), t = std::abs(u.x * (p.y - a.y) - u.y * (p.x - a.x));
    if (caps == LineCap::Round) return r - glm::length(p - (a + std::clamp(s, 0.0, len) * u));
    const double reach = caps == LineCap::Square ? r : 0.0;
    return std::min({s + reach, len + reach - s, r - t});
}

Image draw_plain(Context& ctx, const Scene& scene, int samples = 0,
                 std::vector<glm::vec2>* positions = nullptr) {
    SceneRenderer r(ctx, scene);
    Framebuffer fb(ctx, {.width = scene.width,
                         .height = scene.height,
                         .samples = samples,
                         .color = ColorFormat::RGBA8,
                         .depth = true});
    if (positions) *positions = sample_positions(fb);
    fb.bind();
    r.clear();
    r.draw();
    return fb.read_rgba();
}

} // namespace

TEST_CASE("square and round caps: pixel centres inside the capped shape", "[gl]") {
    auto ctx = make_context(8, 8);
    const glm::dvec2 a{9.3, 11.2}, b{40.6, 29.7};
    for (LineCap caps : {LineCap::Square, LineCap::Round})
        for (double width : {3.4, 9.0}) {
            Scene s = pixel_scene(48, 40);
            s.primitives = {capped(a, b, width, caps)};
            const Image img = draw_plain(*ctx, s, 1);
            int in = 0, out = 0, in_cap = 0;
            for (int y = 0; y < s.height; ++y)
                for (int x = 0; x < s.width; ++x) {
                    const glm::dvec2 c(x + 0.5, y + 0.5);
                    const double v = inside_capped(c, a, b, width, caps);
                    if (std::abs(v) < kBoundaryMargin) continue;
                    INFO(cap_name(caps) << " width " << width << " pixel " << x << "," << y
                                        << " inside-distance " << v);
                    REQUIRE(img.at(x, y).r == (v > 0 ? 1.f : 0.f));
                    (v > 0 ? in : out)++;
                    // Inside the cap but outside the butt rectangle: the cap was drawn.
                    in_cap += v > 0 && inside_capped(c, a, b, width, LineCap::Butt) < 0;
                }
            CHECK(in > 20);
            CHECK(out > 20);
            CHECK(in_cap > 4);
        }
}

TEST_CASE("round caps under 4x multisampling: the union per sample", "[gl]") {
    auto ctx = make_context(8, 8);
    if (max_samples(*ctx) < 4) {
        WARN("no 4x multisampling: per-sample check skipped");
        return;
    }
    const glm::dvec2 a{6.7, 20.1}, b{25.2, 9.4};
    Scene s = pixel_scene(32, 32);
    s.primitives = {capped(a, b, 5.5, LineCap::Round)};
    std::vector<glm::vec2> positions;
    const Image img = draw_plain(*ctx, s, 4, &positions);
    int partial = 0;
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            int in = 0;
            bool ambiguous = false;
            for (auto q : positions) {
                const double v = inside_capped({x + q.x, y + q.y}, a, b, 5.5, LineCap::Round);
                ambiguous |= std::abs(v) < kBoundaryMargin;
                in += v > 0;
            }
            if (ambiguous) continue;
            const double expected = double(in) / double(positions.size());
            INFO("pixel " << x << "," << y << ": " << in << " of " << positions.size());
            // The resolve averages 8-bit samples and rounds once more (test_gl_render.cpp).
            REQUIRE(std::abs(img.at(x, y).r - expected) <= 1.0 / 255 + 1e-6);
            partial += in > 0 && in < int(positions.size());
        }
    CHECK(partial > 5);
}

TEST_CASE("round caps with the depth test: the union's depth, as the reference emulates it",
          "[gl]") {
    // A round-capped line from window depth 0.2 to 0.8 (eye z 0.6 .. -0.6), then a blue square
    // at 0.5: GL_LESS shows the square where the union lies behind it. The reference's
    // emulation (one sample at the pixel centre, fixed geometry) gives the expected image;
    // pixels whose centre lies within the boundary margin of the shape, or within 1e-4 of
    // depth of the square (24-bit depth and float interpolation: ~1e-6), are not compared.
    auto ctx = make_context(8, 8);
    const glm::dvec2 a{8.3, 9.2}, b{34.6, 27.7};
    const double width = 11;
    Scene s = pixel_scene(44, 40);
    s.depth_test = true;
    Primitive l = capped(a, b, width, LineCap::Round);
    l.vertices[0].z = 0.6, l.vertices[1].z = -0.6;
    Primitive t1, t2;
    t1.vertices = {{0, 0, 0}, {44, 0, 0}, {44, 40, 0}};
    t2.vertices = {{0, 0, 0}, {44, 40, 0}, {0, 40, 0}};
    t1.color = t2.color = {0, 0, 1, 1};
    s.primitives = {l, t1, t2};
    const Image img = draw_plain(*ctx, s, 1);
    const ref::Sample centre[] = {{{0.5, 0.5}, 1.0, 0.0}};
    const Image want = ref::render_emulated(s, centre, {.geometry = ref::Geometry::Fixed});
    const double len = glm::length(b - a);
    auto union_depth = [&](glm::dvec2 p) { // the nearest part holding p (window depth)
        const glm::dvec2 u = (b - a) / len;
        const double sa = glm::dot(p - a, u), t = std::abs(u.x * (p.y - a.y) - u.y * (p.x - a.x));
        double z = 2;
        if (sa >= 0 && sa <= len && t <= width / 2) z = 0.2 + 0.6 * sa / len;
        if (glm::length(p - a) <= width / 2) z = std::min(z, 0.2);
        if (glm::length(p - b) <= width / 2) z = std::min(z, 0.8);
        return z;
    };
    int compared = 0, line_shows = 0, square_shows_on_line = 0;
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            const glm::dvec2 c(x + 0.5, y + 0.5);
            const double v = inside_capped(c, a, b, width, LineCap::Round);
            if (std::abs(v) < kBoundaryMargin) continue;
            // The rectangle's own edges matter too: where a disc's half inside the rectangle
            // meets the rectangle's depth, the nearest part changes.
            if (v > 0 && std::abs(union_depth(c) - 0.5) < 1e-4) continue;
            INFO("pixel " << x << "," << y);
            REQUIRE(img.at(x, y) == want.at(x, y));
            ++compared;
            line_shows += v > 0 && img.at(x, y).r == 1.f;
            square_shows_on_line += v > 0 && img.at(x, y).b == 1.f && img.at(x, y).r == 0.f;
        }
    CHECK(compared > 1000);
    CHECK(line_shows > 50);           // the near half (and its cap) in front of the square
    CHECK(square_shows_on_line > 50); // the far half behind it
}

TEST_CASE("coverage shading: square and round caps are the exact capped areas", "[gl][coverage]") {
    auto ctx = make_context(8, 8);
    Scene s = pixel_scene(64, 48);
    s.primitives = {capped({7.3, 9.1}, {51.6, 37.8}, 4.5, LineCap::Square),
                    capped({12.2, 40.3}, {30.9, 27.6}, 2.25, LineCap::Butt),
                    capped({40.4, 8.6}, {56.1, 20.2}, 9.0, LineCap::Round),
                    capped({5.6, 30.3}, {20.1, 44.8}, 0.8, LineCap::Round),
                    capped({33.3, 33.3}, {33.9, 33.1}, 3.0, LineCap::Round)}; // nearly a disc
    Framebuffer target(
        *ctx,
        {.width = s.width, .height = s.height, .color = ColorFormat::RGBA32F, .depth = false});
    target.bind();
    const Functions& gl = ctx->gl();
    gl.ClearColor(0, 0, 0, 0);
    gl.Clear(GL_COLOR_BUFFER_BIT);
    gl.Enable(GL_BLEND);
    gl.BlendFunc(GL_SRC_ALPHA, GL_ONE); // dst += coverage
    SceneRenderer renderer(*ctx, s, Shading::Coverage);
    renderer.draw();
    gl.Disable(GL_BLEND);
    ctx->check();
    const Image got = target.read_rgba();
    // The footprints summed: each line's own exact coverage (they cross; additive blending
    // sums them too).
    std::vector<double> want(std::size_t(s.width) * s.height, 0.0);
    double area = 0;
    for (const ref::Footprint& f : ref::footprints(ref::to_window(s), s)) {
        area += f.sum();
        for (int y = 0; y < s.height; ++y)
            for (int x = 0; x < s.width; ++x)
                want[std::size_t(y) * s.width + x] += f.at(x, y);
    }
    double worst = 0, total = 0;
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            worst = std::max(worst,
                             std::abs(double(got.at(x, y).r) - want[std::size_t(y) * s.width + x]));
            total += got.at(x, y).r;
        }
    // test_gl_coverage.cpp's bound for polygons and discs in windows up to 1024 px (1.5e-4,
    // measured 6.4e-5 there); measured here 3.1e-5 (osmesa and egl alike).
    INFO("worst " << worst);
    CHECK(worst <= 1.5e-4);
    // The caps' area is there (float sums of ~700 pixels: 1e-5 relative).
    CHECK(total == Approx(area).epsilon(1e-5));
}

// ---- The rasterizer's tie rule and vertex snapping, as the emulation models them ----------

namespace {

// Triangles on the half-pixel lattice, overlapping in painter's order: their edges run through
// many pixel centres at many slopes, so the aliased image depends on the fill rule everywhere
// along them; the vertices are exact at any snapping of 1/2 px or finer. All inside the window:
// a triangle the driver clips at the window's sides gets new vertices whose edges are the old
// ones only to float rounding, which decides their ties (the emulation clips at near and far
// only; measured on llvmpipe: 0.1-0.25% of pixels off when vertices lie 2 px outside).
Scene edges_through_centres(int size, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> half(0, 2 * size);
    std::uniform_real_distribution<double> u(0.1, 1);
    Scene s = pixel_scene(size, size);
    s.background = {0, 0, 0, 1};
    for (int k = 0; k < 60; ++k) {
        auto v = [&] { return glm::dvec3(half(rng) / 2.0, half(rng) / 2.0, 0); };
        s.primitives.push_back(build::triangle(v(), v(), v(), {u(rng), u(rng), u(rng), 1}));
    }
    return s;
}

ref::FillRule model_of(const FillRule& r) {
    return r.top_edge_inside
               ? (r.left_edge_inside ? ref::FillRule::TopLeft : ref::FillRule::TopRight)
               : (r.left_edge_inside ? ref::FillRule::BottomLeft : ref::FillRule::BottomRight);
}

// Pixels whose RGB differ between the two images (8-bit values).
int differing_pixels(const Image& a, const Image& b) {
    int n = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x)
            for (int c = 0; c < 3; ++c)
                if (aa::gl::test::byte_of(a.at(x, y)[c]) != aa::gl::test::byte_of(b.at(x, y)[c])) {
                    ++n;
                    break;
                }
    return n;
}

} // namespace

TEST_CASE("the probed fill rule and snapping predict edges through pixel centres", "[gl]") {
    constexpr int kSize = 48;
    auto ctx = make_context(kSize, kSize);
    const Scene scene = edges_through_centres(kSize, 5);
    for (DrawTarget target : {DrawTarget::Fbo, DrawTarget::DefaultFramebuffer}) {
        const FillRule rule = probe_fill_rule(*ctx, target);
        const int bits = probe_snap_bits(*ctx, target, rule);
        INFO((target == DrawTarget::Fbo ? "FBO" : "default framebuffer")
             << ": rule " << rule.name() << ", snap bits " << bits);
        REQUIRE(rule.consistent()); // every driver owns each on-edge sample once
        REQUIRE(bits >= 0);
        CHECK_FALSE(rule.fell_back_to_fbo);
        if (ctx->is_llvmpipe()) {
            // Mesa 22.3.6 llvmpipe: 8 bits (GL_SUBPIXEL_BITS says so too), bottom-left.
            CHECK(bits == 8);
            CHECK(rule.name() == "bottom-left");
        }
        Image gl;
        if (target == DrawTarget::Fbo) {
            gl = draw_plain(*ctx, scene, 1);
        } else {
            SceneRenderer r(*ctx, scene);
            ctx->bind_default_framebuffer();
            r.clear();
            r.draw();
            gl = read_rgba(*ctx, 0, 0, kSize, kSize, ColorFormat::RGBA8);
        }
        ref::EmulateOptions eo;
        eo.geometry = ref::Geometry::Fixed;
        eo.fill_rule = model_of(rule);
        eo.subpixel_bits = bits;
        eo.pass_quantization_bits = 8;
        eo.threads = 1;
        const ref::Sample centre[] = {{{0.5, 0.5}, 1.0, 0.0}};
        const Image predicted = ref::render_emulated(scene, centre, eo);
        // The same scene under the rule mirrored left-right: it must predict worse, or the
        // comparison could not tell the rules apart.
        ref::EmulateOptions other = eo;
        other.fill_rule = model_of({.bottom_edge_inside = rule.bottom_edge_inside,
                                    .top_edge_inside = rule.top_edge_inside,
                                    .left_edge_inside = rule.right_edge_inside,
                                    .right_edge_inside = rule.left_edge_inside});
        const int wrong = differing_pixels(gl, ref::render_emulated(scene, centre, other));
        const int missed = differing_pixels(gl, predicted);
        INFO("pixels off: " << missed << " with the probed rule, " << wrong << " mirrored");
        // llvmpipe's exact fixed-point edge functions: every pixel. Others (softpipe's float
        // scanline edges) may decide a centre within float rounding of a slanted edge either
        // way: at most 1% of the pixels, the samples' --check fraction (Outcome).
        if (ctx->is_llvmpipe())
            CHECK(missed == 0);
        else
            CHECK(missed <= kSize * kSize / 100);
        CHECK(wrong > 2 * missed + kSize / 4);
    }
}
