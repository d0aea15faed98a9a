#include "gl/smooth_strokes.h"

#include "gl/context.h"
#include "gl/functions.h"
#include "gl/shader.h"

#include <algorithm>

namespace aa::gl {
namespace {

// Window positions to NDC in the vertex stage; the colour passes through.
const char* kVertex = R"(#version 330
uniform vec2 u_window;
in vec3 a_position;
in vec4 a_color;
out vec4 v_color;
void main() {
    gl_Position = vec4(a_position.xy / u_window * 2.0 - 1.0, a_position.z * 2.0 - 1.0, 1.0);
    v_color = a_color;
}
)";
const char* kFragment = R"(#version 330
in vec4 v_color;
out vec4 frag_color;
void main() { frag_color = v_color; }
)";

struct Vertex {
    float x, y, z, r, g, b, a;
};

} // namespace

bool clip_to_guard(glm::dvec3& a, glm::dvec3& b, double w, double h, double margin) {
    double t0 = 0, t1 = 1;
    const glm::dvec3 d = b - a;
    const double p[4] = {-d.x, d.x, -d.y, d.y};
    const double q[4] = {a.x + margin, w + margin - a.x, a.y + margin, h + margin - a.y};
    for (int k = 0; k < 4; ++k) {
        if (p[k] == 0) {
            if (q[k] < 0) return false;
            continue;
        }
        const double t = q[k] / p[k];
        if (p[k] < 0)
            t0 = std::max(t0, t);
        else
            t1 = std::min(t1, t);
    }
    if (t0 > t1) return false;
    const glm::dvec3 a0 = a;
    a = a0 + t0 * d;
    b = a0 + t1 * d;
    return true;
}

SmoothStrokes::SmoothStrokes(Context& ctx, std::span<const Stroke> strokes, int width, int height)
    : ctx_(ctx), strokes_(strokes.begin(), strokes.end()) {
    std::vector<Vertex> vertices;
    for (const Stroke& s : strokes) {
        glm::dvec3 a = s.a, b = s.b;
        // A point far outside cannot reach the window; a line is cut 16 px + its width out.
        const double margin = 16.0 + s.size;
        if (s.is_line ? !clip_to_guard(a, b, width, height, margin)
                      : (a.x < -margin || a.y < -margin || a.x > width + margin ||
                         a.y > height + margin)) {
            first_.push_back(-1);
            continue;
        }
        const unsigned mode = s.is_line ? GL_LINES : GL_POINTS;
        if (batches_.empty() || batches_.back().mode != mode || batches_.back().size != s.size)
            batches_.push_back({mode, s.size, int(vertices.size()), 0});
        first_.push_back(int(vertices.size()));
        const glm::vec4 c = s.color;
        for (const glm::dvec3& v : s.is_line ? std::vector{a, b} : std::vector{a})
            vertices.push_back({float(v.x), float(v.y), float(v.z), c.r, c.g, c.b, c.a});
        batches_.back().count += s.is_line ? 2 : 1;
    }
    const char* attributes[] = {"a_position", "a_color"};
    program_ = std::make_unique<Program>(ctx, ShaderSources{kVertex, "", kFragment}, attributes, 2);
    program_->use();
    const Functions& gl = ctx.gl();
    gl.Uniform2f(program_->uniform("u_window"), float(width), float(height));
    gl.GenVertexArrays(1, &vao_);
    gl.GenBuffers(1, &vbo_);
    gl.BindVertexArray(vao_);
    gl.BindBuffer(GL_ARRAY_BUFFER, vbo_);
    gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(vertices.size() * sizeof(Vertex)), vertices.data(),
                  GL_STATIC_DRAW);
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), nullptr);
    gl.EnableVertexAttribArray(1);
    gl.VertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, sizeof(Vertex),
                           reinterpret_cast<const void*>(3 * sizeof(float)));
    gl.BindVertexArray(0);
    gl.BindBuffer(GL_ARRAY_BUFFER, 0);
    ctx.check();
}

SmoothStrokes::~SmoothStrokes() {
    ctx_.gl().DeleteVertexArrays(1, &vao_);
    ctx_.gl().DeleteBuffers(1, &vbo_);
}

void SmoothStrokes::draw() {
    draw(batches_);
}

void SmoothStrokes::draw_one(std::size_t k) {
    if (first_[k] < 0) return;
    const Stroke& s = strokes_[k];
    draw(
        {{s.is_line ? GLenum(GL_LINES) : GLenum(GL_POINTS), s.size, first_[k], s.is_line ? 2 : 1}});
}

void SmoothStrokes::draw(const std::vector<Batch>& batches) {
    ctx_.make_current();
    const Functions& gl = ctx_.gl();
    GLint program = 0, vao = 0;
    gl.GetIntegerv(GL_CURRENT_PROGRAM, &program);
    gl.GetIntegerv(GL_VERTEX_ARRAY_BINDING, &vao);
    program_->use();
    gl.BindVertexArray(vao_);
    for (const Batch& b : batches) {
        (b.mode == GL_LINES ? gl.LineWidth : gl.PointSize)(b.size);
        gl.DrawArrays(b.mode, b.first, b.count);
    }
    gl.BindVertexArray(GLuint(vao));
    gl.UseProgram(GLuint(program));
    ctx_.check();
}

} // namespace aa::gl
