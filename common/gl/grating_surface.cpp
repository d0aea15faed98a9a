#include "gl/grating_surface.h"

#include "gl/context.h"
#include "gl/functions.h"

namespace aa::gl {

namespace {

const char* kFragment = R"(#version 400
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
    : ctx_(ctx), program_(ctx, {FullscreenPass::window_vertex_shader(), "", kFragment}),
      pass_(ctx) {
    program_.use();
    ctx.gl().Uniform2f(program_.uniform("k"), float(grating.k.x), float(grating.k.y));
    program_.set("phase", float(grating.phase));
    ctx.check();
}

void GratingSurface::draw(int width, int height) {
    program_.use();
    ctx_.gl().Uniform2f(program_.uniform("size"), float(width), float(height));
    pass_.draw();
}

} // namespace aa::gl
