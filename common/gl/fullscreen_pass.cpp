#include "gl/fullscreen_pass.h"

#include "gl/context.h"
#include "gl/functions.h"

namespace aa::gl {

VertexArray::VertexArray(Context& ctx) : ctx_(ctx) {
    ctx.make_current();
    ctx.gl().GenVertexArrays(1, &vao_);
    ctx.check();
}

VertexArray::~VertexArray() {
    try {
        ctx_.make_current();
        ctx_.gl().DeleteVertexArrays(1, &vao_);
    } catch (...) {
        // The context is gone, and the vertex array with it.
    }
}

void VertexArray::bind() {
    ctx_.gl().BindVertexArray(vao_);
}

const char* FullscreenPass::vertex_shader() {
    // Corners (-1, -1), (3, -1), (-1, 3): the triangle's clip to the viewport is the square.
    return R"(#version 330
void main() {
    vec2 p = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
    gl_Position = vec4(p, 0.0, 1.0);
}
)";
}

const char* FullscreenPass::window_vertex_shader() {
    // The same corners, each at window position (corner + 1) / 2 * size.
    return R"(#version 400
uniform vec2 size;
noperspective out vec2 window_pos;
void main() {
    vec2 p = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
    gl_Position = vec4(p, 0.0, 1.0);
    window_pos = (p + 1.0) * 0.5 * size;
}
)";
}

FullscreenPass::FullscreenPass(Context& ctx) : ctx_(ctx), vao_(ctx) {}

void FullscreenPass::draw() {
    vao_.bind();
    ctx_.gl().DrawArrays(GL_TRIANGLES, 0, 3);
    ctx_.check();
}

} // namespace aa::gl
