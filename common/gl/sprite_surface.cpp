#include "gl/sprite_surface.h"

#include "gl/context.h"
#include "gl/functions.h"

#include <algorithm>
#include <string>

namespace aa::gl {

namespace {

// The triangle (0, 0), (2, 0), (0, 2) in units of the viewport covers it (as GratingSurface).
const char* kVertex = R"(#version 400
uniform vec2 size;
noperspective out vec2 window_pos;
void main() {
    vec2 corner = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
    gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
    window_pos = corner * size;
})";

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
    : ctx_(ctx), program_(ctx, {kVertex, "", fragment(mask.has_value())}), vao_(ctx) {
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
    vao_.bind();
    ctx_.gl().DrawArrays(GL_TRIANGLES, 0, 3);
    ctx_.check();
}

} // namespace aa::gl
