// The filter profile GLSL generated from patterns/filter.h (Filter::glsl) against Filter::eval1,
// rendered through GL: the shaders that filter (overdraw's downsample pass) use it.
#include <catch2/catch.hpp>

#include "gl/context.h"
#include "gl/framebuffer.h"
#include "gl/fullscreen_pass.h"
#include "gl/shader.h"
#include "patterns/filter.h"
#include "test_gl_common.h"

#include <cmath>

using namespace aa;
using namespace aa::gl;
using aa::gl::test::make_context;

TEST_CASE("the generated GLSL filter profile agrees with Filter::eval1", "[gl][filter]") {
    const Filter filter = GENERATE(Filter::box(), Filter::tent(), Filter::gaussian(),
                                   Filter::tent(1.7), Filter::gaussian(2.0, 0.7));
    INFO(filter.name() << " radius " << filter.radius << " sigma " << filter.sigma);
    const int w = 1024;
    auto ctx = make_context(w, 1);
    Framebuffer target(*ctx,
                       {.width = w, .height = 1, .color = ColorFormat::RGBA32F, .depth = false});
    // Offsets d sweep past the support on both sides, so the cut at the radius is tested too.
    const std::string fragment = "#version 330\n" + filter.glsl("profile") + R"(
uniform float lo, step;
out vec4 frag_color;
void main() {
    float d = lo + (floor(gl_FragCoord.x) + 0.5) * step;
    frag_color = vec4(profile(d), d, 0.0, 1.0);
}
)";
    Program program(*ctx, {FullscreenPass::vertex_shader(), "", fragment});
    const double reach = filter.radius + 0.25;
    program.set("lo", float(-reach));
    program.set("step", float(2 * reach / w));
    target.bind();
    FullscreenPass pass(*ctx);
    program.use();
    pass.draw();
    const Image img = target.read_rgba();
    int compared = 0, zeros = 0;
    for (int x = 0; x < w; ++x) {
        const double d = img.at(x, 0).g; // the float offset GL used
        // The box jumps at its radius: a float d within rounding of it may fall either side.
        if (filter.kind == FilterKind::Box && std::abs(std::abs(d) - filter.radius) < 1e-5)
            continue;
        const double want = filter.eval1(d), got = img.at(x, 0).r;
        INFO("d = " << d);
        // float arithmetic on values <= radius (< 2.5 here): a few ulps, 2e-6 absolute; GL's
        // exp is allowed 3 + 2|x| ulps (GLSL 4.60, 8.1), |x| <= 8 here: under 1e-5 of values
        // <= 1. A wrong constant (sigma off by 10 %) errs by more than 0.03.
        REQUIRE(std::abs(got - want) <= (filter.kind == FilterKind::Gaussian ? 1e-5 : 2e-6));
        ++compared;
        zeros += want == 0.0;
    }
    CHECK(compared > w * 9 / 10);
    CHECK(zeros > 0); // the sweep did reach past the support
}
