#include "gl/msaa_resolve.h"

#include "core/errors.h"
#include "gl/context.h"
#include "gl/functions.h"

#include <algorithm>

namespace aa::gl {

std::string ShaderResolve::fragment_shader(const Filter& filter, int sample_count) {
    return "#version 330\n#define SAMPLES " + std::to_string(sample_count) + "\n" +
           filter.glsl("profile") + R"(
uniform sampler2DMS samples_tex; // (W + 2A) x (H + 2A) pixels of SAMPLES samples each
uniform vec2 positions[SAMPLES]; // each sample's position in its pixel (glGetMultisamplefv)
uniform int apron;               // A: pixels of apron on every side, and the filter's reach
out vec4 colour;

void main() {
    ivec2 pixel = ivec2(floor(gl_FragCoord.xy)) + apron; // in the target with its apron
    vec2 centre = vec2(pixel) + 0.5;
    vec4 sum = vec4(0.0);
    float weights = 0.0;
    for (int b = -apron; b <= apron; ++b)
        for (int a = -apron; a <= apron; ++a) {
            ivec2 q = pixel + ivec2(a, b);
            for (int s = 0; s < SAMPLES; ++s) {
                vec2 d = vec2(q) + positions[s] - centre;
                float w = profile(d.x) * profile(d.y);
                sum += w * texelFetch(samples_tex, q, s);
                weights += w;
            }
        }
    colour = sum / weights;
})";
}

ShaderResolve::ShaderResolve(Context& ctx, const Filter& filter,
                             const std::vector<glm::vec2>& positions, int width, int height)
    : ctx_(ctx), apron_(filter.apron_px()),
      program_(ctx, {FullscreenPass::vertex_shader(), "",
                     fragment_shader(filter, std::max<int>(1, int(positions.size())))}),
      result_(ctx,
              {.width = width, .height = height, .color = ColorFormat::RGBA32F, .depth = false}),
      pass_(ctx) {
    if (positions.empty())
        throw BadInput("shader resolve: the target has no sample positions (single-sampled)");
    program_.set("samples_tex", 0);
    program_.set("apron", apron_);
    for (std::size_t k = 0; k < positions.size(); ++k) {
        const std::string name = "positions[" + std::to_string(k) + "]";
        ctx.gl().Uniform2f(program_.uniform(name.c_str()), positions[k].x, positions[k].y);
    }
    ctx.check();
}

void ShaderResolve::resolve(const Framebuffer& msaa) {
    result_.bind();
    program_.use();
    ctx_.gl().ActiveTexture(GL_TEXTURE0);
    ctx_.gl().BindTexture(GL_TEXTURE_2D_MULTISAMPLE, msaa.color_texture());
    pass_.draw();
    ctx_.gl().BindTexture(GL_TEXTURE_2D_MULTISAMPLE, 0);
    ctx_.check();
}

} // namespace aa::gl
