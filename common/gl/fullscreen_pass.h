// Runs a fragment shader once per pixel of the bound target: one triangle that covers the
// viewport, its corners made from gl_VertexID, so no vertex buffer is needed (core GL still
// wants a vertex array object bound, which the pass owns).
#pragma once

namespace aa::gl {

class Context;

// A vertex array object, deleted with its owner.
class VertexArray {
  public:
    explicit VertexArray(Context& ctx);
    ~VertexArray();
    VertexArray(const VertexArray&) = delete;
    VertexArray& operator=(const VertexArray&) = delete;

    void bind();
    unsigned id() const { return vao_; }

  private:
    Context& ctx_;
    unsigned vao_ = 0;
};

class FullscreenPass {
  public:
    // The vertex stage of every program drawn by a pass (GLSL 3.30).
    static const char* vertex_shader();
    // The same triangle with the window position for the fragment stage (GLSL 4.00): the
    // program sets `uniform vec2 size` to the viewport's size and reads
    // `noperspective in vec2 window_pos`, interpolated where GL shades (the pixel centre, or
    // each sample's position with sample shading): for procedural surfaces.
    static const char* window_vertex_shader();

    explicit FullscreenPass(Context& ctx);
    // Draws the triangle with the program in use; the pass's vertex array stays bound.
    void draw();

  private:
    Context& ctx_;
    VertexArray vao_;
};

} // namespace aa::gl
