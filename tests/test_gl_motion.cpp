// SceneRenderer under motion: a turning primitive (moved in double and re-uploaded at each new
// time), together with translating and still ones, lands where the reference puts it
// (Primitive::at_time in ref::to_window), seen through one sample per pixel centre; so do moving
// primitives that reach 9e9 px out or slide out of the guard band (clipped at each time). And
// motion_blur's time loop: its static-scene optimisations against the full redraw.
#include <catch2/catch.hpp>

#include "core/errors.h"
#include "gl/accumulator.h"
#include "gl/context.h"
#include "gl/framebuffer.h"
#include "gl/scene_renderer.h"
#include "motion_blur/technique.h"
#include "reference/reference.h"
#include "test_gl_common.h"

#include <algorithm>
#include <array>
#include <cmath>

using namespace aa;
using namespace aa::gl;
using aa::gl::test::make_context;

namespace {

Primitive tri(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c, glm::dvec4 colour) {
    Primitive p;
    p.vertices = {{a, 0}, {b, 0}, {c, 0}};
    p.color = colour;
    return p;
}

// A wheel of 5 thin spokes turning 100 degrees and moving 6 px right, over a still bar and
// beside a translating triangle.
Scene wheel_scene() {
    Scene s;
    s.width = 48, s.height = 40;
    s.projection = {Projection::Kind::Ortho, 0, 48, 0, 40, -1, 1};
    s.background = {0, 0, 0, 1};
    s.primitives.push_back(tri({0, 2}, {48, 2}, {0, 6}, {0, 0, 1, 1})); // still
    for (int k = 0; k < 5; ++k) {
        const double a = k * 2 * M_PI / 5, b = a + 0.2;
        Primitive spoke = tri({18, 20}, {18 + 15 * std::cos(a), 20 + 15 * std::sin(a)},
                              {18 + 15 * std::cos(b), 20 + 15 * std::sin(b)}, {1, 1, 1, 1});
        spoke.motion_rotate = {{18, 20, 0}, {0, 0, 1}, 100};
        spoke.motion_translate = {6, 0, 0};
        s.primitives.push_back(spoke);
    }
    Primitive slide = tri({38, 30}, {46, 30}, {38, 38}, {1, 0, 0, 1});
    slide.motion_translate = {-4, -3, 0};
    s.primitives.push_back(slide);
    return s;
}

int pixels_differing(const Image& a, const Image& b) {
    int n = 0;
    for (std::size_t i = 0; i < a.rgba.size(); i += 4)
        n += a.rgba[i] != b.rgba[i] || a.rgba[i + 1] != b.rgba[i + 1] ||
             a.rgba[i + 2] != b.rgba[i + 2];
    return n;
}

} // namespace

TEST_CASE("motion: turning primitives land where the reference puts them", "[gl]") {
    const Scene s = wheel_scene();
    auto ctx = make_context(s.width, s.height);
    SceneRenderer r(*ctx, s);
    ctx->bind_default_framebuffer();
    auto at = [&](double t) {
        r.clear();
        r.draw(s.projection.matrix(), t);
        return read_rgba(*ctx, 0, 0, s.width, s.height, ColorFormat::RGBA8);
    };
    ref::EmulateOptions o;
    o.geometry = ref::Geometry::Fixed;
    o.threads = 1;
    const Image first = at(0.3);
    for (double t : {0.0, 0.3, 0.55, 1.0}) {
        const ref::Sample centre[] = {{{0.5, 0.5}, 1.0, t}};
        const Image want = ref::render_emulated(s, centre, o);
        const Image got = at(t);
        INFO("t = " << t);
        // The vertices are the same doubles rounded to float after recentring (<= 1e-6 px
        // apart): a pixel may differ only where its centre lies within that of a snapped edge,
        // or on an edge the fill rule decides (the emulation's default here is top-left).
        // Measured: 0 pixels of 1920 on both backends; 3 allowed for such ties.
        CHECK(pixels_differing(got, want) <= 3);
    }
    // Drawing other times in between changes nothing at t = 0.3 (the upload follows the time).
    CHECK(pixels_differing(at(0.3), first) == 0);
    // And the wheel really turns: t = 0 and t = 1 differ in many pixels.
    CHECK(pixels_differing(at(0.0), at(1.0)) > 100);
}

TEST_CASE("motion: moving primitives reaching far outside are clipped at the time drawn", "[gl]") {
    // A triangle whose long edge (slope 1.13 through (24.31, 18.17): through no pixel centre at
    // the times drawn) crosses the window, its other vertices 9e9 px away, moving 5.3 px right;
    // between a still triangle under it and one over it, beside a square that slides 1e4 px out of
    // the window (gone by t = 1). The far one's float32 vertices 9e9 px out once drew a wrong
    // quarter of the window; both are now moved to the time in double and clipped as still
    // primitives are, in file order with the others.
    Scene s;
    s.width = 48, s.height = 40;
    s.projection = {Projection::Kind::Ortho, 0, 48, 0, 40, -1, 1};
    s.background = {0, 0, 0, 1};
    const double R = 9e9;
    s.primitives.push_back(tri({2, 30}, {20, 31}, {6, 39}, {0, 0, 1, 1}));
    Primitive far = tri({24.31 - R, 18.17 - 1.13 * R}, {24.31 + R, 18.17 + 1.13 * R},
                        {24.31 + R, 18.17 - 1.13 * R}, {1, 1, 1, 1});
    far.motion_translate = {5.3, 0, 0};
    s.primitives.push_back(far);
    s.primitives.push_back(tri({20, 6}, {34, 8}, {26, 22}, {1, 0, 0, 1}));
    for (const auto& [a, b, c] : {std::array<glm::dvec2, 3>{{{2, 2}, {10, 2}, {10, 10}}},
                                  std::array<glm::dvec2, 3>{{{2, 2}, {10, 10}, {2, 10}}}}) {
        Primitive slide = tri(a, b, c, {0, 1, 0, 1});
        slide.motion_translate = {1e4, 0, 0};
        s.primitives.push_back(slide);
    }
    auto ctx = make_context(s.width, s.height);
    SceneRenderer r(*ctx, s);
    ctx->bind_default_framebuffer();
    ref::EmulateOptions o;
    o.geometry = ref::Geometry::Fixed;
    o.threads = 1;
    for (double t : {0.0, 0.5, 1e-3, 1.0}) {
        r.clear();
        r.draw(s.projection.matrix(), t);
        const Image got = read_rgba(*ctx, 0, 0, s.width, s.height, ColorFormat::RGBA8);
        const ref::Sample centre[] = {{{0.5, 0.5}, 1.0, t}};
        INFO("t = " << t);
        // As in the turning test: the same doubles, rounded to float after recentring; a pixel
        // may differ only where its centre lies on or within ~1e-6 px of an edge. Measured: 0
        // pixels of 1920 on both backends; 3 allowed for such ties. Drawn unclipped (before
        // the fix), 683-693 of the 1920 differed at every time.
        CHECK(pixels_differing(got, ref::render_emulated(s, centre, o)) <= 3);
    }
}

namespace {

// Still parts first (a bar along the bottom, a triangle in the top right corner), then moving
// ones that pass over the black background only: a square sliding 10 px right and a spoke
// turning 90 degrees about a hub clear of the still parts. Here the book's `accum` (moving
// parts on black added to the static frame) and `restore` (static frame copied back under each
// time sample) must show what redrawing everything shows.
Scene over_black_scene() {
    Scene s;
    s.width = 48, s.height = 40;
    s.projection = {Projection::Kind::Ortho, 0, 48, 0, 40, -1, 1};
    s.background = {0, 0, 0, 1};
    s.primitives.push_back(tri({0, 0}, {48, 0}, {48, 5}, {0.2, 0.4, 0.9, 1}));
    s.primitives.push_back(tri({0, 0}, {48, 5}, {0, 5}, {0.2, 0.4, 0.9, 1}));
    s.primitives.push_back(tri({38, 30}, {47, 32}, {40, 39}, {0.9, 0.5, 0.1, 1}));
    for (const auto& [a, b, c] : {std::array<glm::dvec2, 3>{{{3, 10}, {11, 10}, {11, 18}}},
                                  std::array<glm::dvec2, 3>{{{3, 10}, {11, 18}, {3, 18}}}}) {
        Primitive slide = tri(a, b, c, {1, 1, 1, 1});
        slide.motion_translate = {10, 0, 0};
        s.primitives.push_back(slide);
    }
    Primitive spoke = tri({26, 24}, {36, 26}, {36, 22}, {1, 0.85, 0.3, 1});
    spoke.motion_rotate = {{26, 24, 0}, {0, 0, 1}, 90};
    s.primitives.push_back(spoke);
    return s;
}

} // namespace

TEST_CASE("motion blur: the static-scene optimisations show the full redraw over black", "[gl]") {
    using motion_blur::StaticOpt;
    const Scene s = over_black_scene();
    auto ctx = make_context(s.width, s.height);
    Accumulator accum(*ctx, AccumPath::Auto, s.width, s.height);
    INFO(to_string(accum.path()));
    const std::vector<WeightedSample> samples = motion_blur::box_time_samples(8);
    auto frame = [&](StaticOpt opt) {
        motion_blur::TimeLoop loop(*ctx, s, opt, accum);
        loop.accumulate(samples);
        return accum.result();
    };
    const Image full = frame(StaticOpt::None);
    // The blur is really there: the frame differs from the scene at mid-shutter.
    const ref::Sample centre[] = {{{0.5, 0.5}, 1.0, 0.5}};
    ref::EmulateOptions o;
    o.threads = 1;
    CHECK(pixels_differing(full, ref::render_emulated(s, centre, o)) > 50);
    for (StaticOpt opt : {StaticOpt::Accum, StaticOpt::Restore}) {
        INFO(motion_blur::to_string(opt));
        const Image got = frame(opt);
        float worst = 0;
        for (std::size_t i = 0; i < got.rgba.size(); ++i)
            worst = std::max(worst, std::abs(got.rgba[i] - full.rgba[i]));
        INFO("worst " << double(worst));
        if (opt == StaticOpt::Restore) {
            // Every pass shows the same pixels as the full redraw's, added with the same
            // weights in the same order: the same sums. Measured 0 on llvmpipe and softpipe.
            CHECK(worst == 0.0f);
        } else {
            // Other terms (the static frame loaded with weight 1, then the moving part on
            // black): each of the 9 adds rounds by at most 2^-24 of a partial sum <= 1.
            // Measured 2^-24 (one rounding) on llvmpipe and softpipe.
            CHECK(worst <= 9 * std::ldexp(1.0f, -24));
        }
    }
    // Time samples off the pixel centre are refused: the static scene is drawn there once.
    motion_blur::TimeLoop loop(*ctx, s, StaticOpt::Accum, accum);
    std::vector<WeightedSample> jittered = samples;
    jittered[3].position = {0.25, 0.75};
    CHECK_THROWS_AS(loop.accumulate(jittered), BadInput);
}
