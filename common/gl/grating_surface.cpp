#include "gl/grating_surface.h"

#include "gl/context.h"
#include "gl/functions.h"

namespace aa::gl {

namespace {

// The triangle (0, 0), (2, 0), (0, 2) in units of the viewport covers it; its window position
// is the corner times the viewport's size, interpolated without perspective.
const char* kVertex = R"(#version 330
uniform vec2 size;
noperspective out vec2 window_pos;
void main() {
    vec2 corner = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
    gl_Position = vec4(corner * 2.0 - 1.0, 0.0, 1.0);
    window_pos = corner * size;
})";

const char* kFragment = R"(#version 330
uniform vec2 k;
uniform float phase;
noperspective in vec2 window_pos;
out vec4 colour;
void main() {
    float v = 0.5 + 0.5 * cos(dot(k, window_pos) + phase);
    colour = vec4(v, v, v, 1.0);
})";

} // namespace

GratingSurface::GratingSurface(Context& ctx, const ref::Grating& grating)
    : ctx_(ctx), program_(ctx, {kVertex, "", kFragment}), vao_(ctx) {
    program_.use();
    ctx.gl().Uniform2f(program_.uniform("k"), float(grating.k.x), float(grating.k.y));
    program_.set("phase", float(grating.phase));
    ctx.check();
}

void GratingSurface::draw(int width, int height) {
    program_.use();
    ctx_.gl().Uniform2f(program_.uniform("size"), float(width), float(height));
    vao_.bind();
    ctx_.gl().DrawArrays(GL_TRIANGLES, 0, 3);
    ctx_.check();
}

} // namespace aa::gl
