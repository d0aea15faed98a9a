#include "gl/sprite_surface.h"

#include "gl/context.h"
#include "gl/functions.h"

#include <algorithm>
#include <string>

namespace aa::gl {

namespace {

std::string fragment(bool write_mask) {
    return std::string("#version 400\n") + (write_mask ? "#define WRITE_MASK\n" : "") + R"(
uniform vec2 centre;
uniform float radius, soft;
uniform int mask;
noperspective in vec2 window_pos;
out vec4 colour;
void main() {
    float alpha = clamp((radius - distance(window_pos, centre)) / soft + 0.5, 0.0, 1.0);
    colour = vec4(1.0, 1.0, 1.0, alpha);
#ifdef WRITE_MASK
    gl_SampleMask[0] = mask;
#endif
})";
}

} // namespace

double Sprite::alpha(glm::dvec2 p) const {
    return std::clamp((radius - glm::distance(p, centre)) / soft + 0.5, 0.0, 1.0);
}

SpriteSurface::SpriteSurface(Context& ctx, const Sprite& sprite, std::optional<unsigned> mask)
    : ctx_(ctx),
      program_(ctx, {FullscreenPass::window_vertex_shader(), "", fragment(mask.has_value())}),
      pass_(ctx) {
    program_.use();
    ctx.gl().Uniform2f(program_.uniform("centre"), float(sprite.centre.x), float(sprite.centre.y));
    program_.set("radius", float(sprite.radius));
    program_.set("soft", float(sprite.soft));
    if (mask) program_.set("mask", int(*mask));
    ctx.check();
}

void SpriteSurface::draw(int width, int height) {
    program_.use();
    ctx_.gl().Uniform2f(program_.uniform("size"), float(width), float(height));
    pass_.draw();
}

} // namespace aa::gl
