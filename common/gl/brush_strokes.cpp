#include "gl/brush_strokes.h"

#include "core/errors.h"
#include "geometry/window.h"
#include "gl/context.h"
#include "gl/functions.h"
#include "gl/shader.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace aa::gl {
namespace {

// GL_MODULATE of the vertex colour by an alpha texture: (rgb, a x texture alpha). The window
// transform is the fixed path's projection matrix (below), written out.
const char* kVertex = R"(#version 330
uniform vec2 u_window;
in vec3 a_position;
in vec2 a_texcoord;
in vec4 a_color;
out vec2 v_texcoord;
out vec4 v_color;
void main() {
    gl_Position = vec4(a_position.xy / u_window * 2.0 - 1.0, a_position.z * 2.0 - 1.0, 1.0);
    v_texcoord = a_texcoord;
    v_color = a_color;
}
)";
const char* kFragment = R"(#version 330
uniform sampler2D u_brush;
in vec2 v_texcoord;
in vec4 v_color;
out vec4 frag_color;
void main() { frag_color = vec4(v_color.rgb, v_color.a * texture(u_brush, v_texcoord).a); }
)";

struct Vertex {
    float x, y, z, s, t, r, g, b, a;
};

// Two triangles of the quad p00 p10 p11 p01 (counter-clockwise), each corner with (s, t).
void quad(std::vector<Vertex>& out, const glm::dvec3 p[4], const glm::dvec2 st[4], glm::vec4 c) {
    for (int k : {0, 1, 2, 0, 2, 3})
        out.push_back({float(p[k].x), float(p[k].y), float(p[k].z), float(st[k].x), float(st[k].y),
                       c.r, c.g, c.b, c.a});
}

// Texture coordinates map the brush's [-1, 1] to [-size, size] pixels about the centre (a
// point's size, a line's width); the shape is the inner half, [-size/2, size/2]. The quads
// reach `reach` pixels beyond the shape, sampling the border (alpha 0) where they leave the
// texture: the filtered rim reaches half a texel beyond the shape and linear reconstruction a
// texel more, 1.5 texels, and trilinear filtering blends in the next level, whose texels are up
// to 2 px (the level of detail puts a texel between 1/2 and 1 px, the next one twice that); a
// magnified brush's texels are 2 size / T px.
double reach_px(double size, int texels) {
    return 1.5 * std::max(2.0, 2.0 * size / texels);
}

// A line of width w from a to b: its caps and middle (brush_strokes.h), in window space.
void line_quads(std::vector<Vertex>& out, glm::dvec3 a, glm::dvec3 b, double w, double reach,
                glm::vec4 c) {
    const glm::dvec2 d = glm::dvec2(b) - glm::dvec2(a);
    const double L = glm::length(d);
    if (!(L > 0)) return;
    const glm::dvec2 along = d / L, across(-along.y, along.x);
    const double h = 0.5 * w + reach; // half-extent from the segment and its ends
    auto tex = [&](double px) { return 0.5 + px / (2 * w); }; // pixels from the centre -> s, t
    auto at = [&](double u, double v) {
        const glm::dvec2 p = glm::dvec2(a) + u * along + v * across;
        return glm::dvec3(p, a.z + (b.z - a.z) * (u / L));
    };
    auto span = [&](double u0, double u1, double s0, double s1) {
        const glm::dvec3 p[4] = {at(u0, -h), at(u1, -h), at(u1, h), at(u0, h)};
        const glm::dvec2 st[4] = {{s0, tex(-h)}, {s1, tex(-h)}, {s1, tex(h)}, {s0, tex(h)}};
        quad(out, p, st, c);
    };
    // The caps reach w / 2 into the line; the middle samples s = 3/4 (half a width in: the
    // band alone at every level of two texels or more).
    const double cut = std::min(0.5 * w, 0.5 * L);
    span(-h, cut, tex(-h), tex(cut));                  // start cap
    if (L > w) span(0.5 * w, L - 0.5 * w, 0.75, 0.75); // middle, stretched
    span(L - cut, L + h, tex(cut), tex(-h));           // end cap, mirrored
}

GLenum min_filter(BrushFilter f, bool mipmaps) {
    switch (f) {
    case BrushFilter::Nearest:
        return mipmaps ? GL_NEAREST_MIPMAP_NEAREST : GL_NEAREST;
    case BrushFilter::Linear:
        return mipmaps ? GL_LINEAR_MIPMAP_NEAREST : GL_LINEAR;
    case BrushFilter::Trilinear:
        return GL_LINEAR_MIPMAP_LINEAR;
    }
    return GL_LINEAR;
}

} // namespace

std::vector<SceneStroke> scene_strokes(const Scene& scene) {
    return scene_strokes(scene, geom::to_window(scene));
}

std::vector<SceneStroke> scene_strokes(const Scene& scene, const geom::WindowScene& window) {
    // The window primitives the reference integrates (geometry/window.h), read back as the
    // strokes they came from: a line's clipped window segment with its depth plane's values at
    // the ends, a point's centre and depth.
    std::vector<SceneStroke> out;
    for (const geom::WindowPrimitive& w : window.primitives) {
        const Primitive& p = scene.primitives[w.source];
        // A round cap's disc (a `continues` part) is drawn by the line-end brush itself.
        if (w.continues || p.type == PrimitiveType::Triangle) continue;
        SceneStroke ss;
        ss.source = w.source;
        Stroke& st = ss.brush.stroke;
        st.color = glm::vec4(p.color);
        if (p.type == PrimitiveType::Line) {
            st.is_line = true;
            st.size = float(p.width);
            ss.brush.caps = p.caps;
            st.a = {w.segment_a, w.depth.at(w.segment_a.x, w.segment_a.y)};
            st.b = {w.segment_b, w.depth.at(w.segment_b.x, w.segment_b.y)};
        } else {
            st.is_line = false;
            st.size = float(p.size);
            st.a = {w.center, w.depth.c}; // a point's plane is constant
        }
        out.push_back(ss);
    }
    return out;
}

BrushStrokes::BrushStrokes(Context& ctx, std::span<const BrushStroke> strokes,
                           const BrushSet& brushes, BrushFilter filter, bool mipmaps,
                           BrushPipeline pipeline, int width, int height)
    : ctx_(ctx), pipeline_(pipeline), width_(width), height_(height) {
    if (filter == BrushFilter::Trilinear && !mipmaps)
        throw BadInput("trilinear filtering needs mipmaps");
    const Functions& gl = ctx.gl();
    if (pipeline == BrushPipeline::Fixed &&
        !(gl.TexEnvi && gl.EnableClientState && gl.DisableClientState && gl.VertexPointer &&
          gl.TexCoordPointer && gl.ColorPointer && gl.MatrixMode && gl.LoadMatrixf &&
          gl.LoadIdentity))
        throw Unavailable("the fixed-function pipeline (glTexEnvi, client arrays) is missing: "
                          "a core-profile context");

    // The reach follows the texels' size in pixels: a supersampled brush's are smaller.
    auto level0 = [&](const BrushTexture& t) {
        return t.sizes.empty() ? 0 : t.sizes[0] / brushes.supersample;
    };
    const int point_texels = level0(brushes.point);
    const int end_texels[3] = {level0(brushes.ends[0]), level0(brushes.ends[1]),
                               level0(brushes.ends[2])};
    std::vector<Vertex> vertices;
    for (const BrushStroke& bs : strokes) {
        const Stroke& s = bs.stroke;
        glm::dvec3 a = s.a, b = s.b;
        // A point's quad reaches size/2 + reach from its centre, a line's caps as far beyond
        // its ends: cut 16 px + size further, so that no cut end's cap can reach the window.
        const int texels = s.is_line ? end_texels[int(bs.caps)] : point_texels;
        const double reach = reach_px(s.size, std::max(1, texels));
        const double margin = 16.0 + s.size + reach;
        const bool out_of_reach = s.is_line ? !clip_to_guard(a, b, width, height, margin)
                                            : (a.x < -margin || a.y < -margin ||
                                               a.x > width + margin || a.y > height + margin);
        const int texture = s.is_line ? 1 + int(bs.caps) : 0;
        const int first = int(vertices.size());
        if (!out_of_reach) {
            if (s.is_line) {
                line_quads(vertices, a, b, s.size, reach, s.color);
            } else {
                const double h = 0.5 * s.size + reach, t0 = 0.5 - h / (2 * s.size),
                             t1 = 0.5 + h / (2 * s.size);
                const glm::dvec3 p[4] = {a + glm::dvec3(-h, -h, 0), a + glm::dvec3(h, -h, 0),
                                         a + glm::dvec3(h, h, 0), a + glm::dvec3(-h, h, 0)};
                const glm::dvec2 st[4] = {{t0, t0}, {t1, t0}, {t1, t1}, {t0, t1}};
                quad(vertices, p, st, s.color);
            }
        }
        const int count = int(vertices.size()) - first;
        one_.push_back({texture, first, count});
        if (!count) continue;
        if (batches_.empty() || batches_.back().texture != texture)
            batches_.push_back({texture, first, 0});
        batches_.back().count += count;
    }
    vertices_ = vertices.size();

    // The textures the strokes use: alpha only, 8 bits, every level uploaded as given.
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    for (int k = 0; k < 4; ++k) {
        const BrushTexture& tex = k == 0 ? brushes.point : brushes.ends[k - 1];
        const bool used = std::any_of(one_.begin(), one_.end(),
                                      [&](const Batch& b) { return b.texture == k && b.count; });
        if (!used) continue;
        if (tex.levels.empty())
            throw std::logic_error("BrushStrokes: no brush texture for a stroke that needs one");
        gl.GenTextures(1, &textures_[k]);
        gl.BindTexture(GL_TEXTURE_2D, textures_[k]);
        const int levels = mipmaps ? int(tex.levels.size()) : 1;
        for (int level = 0; level < levels; ++level) {
            const int n = tex.sizes[level];
            std::vector<std::uint8_t> bytes(std::size_t(n) * n);
            for (std::size_t i = 0; i < bytes.size(); ++i)
                bytes[i] =
                    std::uint8_t(std::lround(std::clamp(tex.levels[level][i], 0.f, 1.f) * 255));
            gl.TexImage2D(GL_TEXTURE_2D, level, GL_ALPHA8, n, n, 0, GL_ALPHA, GL_UNSIGNED_BYTE,
                          bytes.data());
        }
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_BASE_LEVEL, 0);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_LOD_BIAS, brushes.supersample == 2 ? -1 : 0);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, levels - 1);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GLint(min_filter(filter, mipmaps)));
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER,
                         filter == BrushFilter::Nearest ? GL_NEAREST : GL_LINEAR);
        // Outside the texture: the border, whose colour is (0, 0, 0, 0) by default.
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_BORDER);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_BORDER);
    }
    gl.BindTexture(GL_TEXTURE_2D, 0);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 4);

    gl.GenVertexArrays(1, &vao_);
    gl.GenBuffers(1, &vbo_);
    gl.BindVertexArray(vao_);
    gl.BindBuffer(GL_ARRAY_BUFFER, vbo_);
    gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(vertices.size() * sizeof(Vertex)), vertices.data(),
                  GL_STATIC_DRAW);
    auto offset = [](int floats) { return reinterpret_cast<const void*>(floats * sizeof(float)); };
    if (pipeline == BrushPipeline::Shader) {
        const char* attributes[] = {"a_position", "a_texcoord", "a_color"};
        program_ =
            std::make_unique<Program>(ctx, ShaderSources{kVertex, "", kFragment}, attributes, 3);
        program_->use();
        gl.Uniform2f(program_->uniform("u_window"), float(width), float(height));
        gl.Uniform1i(program_->uniform("u_brush"), 0);
        const int sizes[] = {3, 2, 4}, offsets[] = {0, 3, 5};
        for (int k = 0; k < 3; ++k) {
            gl.EnableVertexAttribArray(GLuint(k));
            gl.VertexAttribPointer(GLuint(k), sizes[k], GL_FLOAT, GL_FALSE, sizeof(Vertex),
                                   offset(offsets[k]));
        }
        gl.UseProgram(0);
    } else {
        // Client arrays in the vertex array object (compatibility profile), from the buffer.
        gl.EnableClientState(GL_VERTEX_ARRAY);
        gl.VertexPointer(3, GL_FLOAT, sizeof(Vertex), offset(0));
        gl.EnableClientState(GL_TEXTURE_COORD_ARRAY);
        gl.TexCoordPointer(2, GL_FLOAT, sizeof(Vertex), offset(3));
        gl.EnableClientState(GL_COLOR_ARRAY);
        gl.ColorPointer(4, GL_FLOAT, sizeof(Vertex), offset(5));
    }
    gl.BindVertexArray(0);
    gl.BindBuffer(GL_ARRAY_BUFFER, 0);
    ctx.check();
}

BrushStrokes::~BrushStrokes() {
    const Functions& gl = ctx_.gl();
    for (unsigned& t : textures_)
        if (t) gl.DeleteTextures(1, &t);
    gl.DeleteVertexArrays(1, &vao_);
    gl.DeleteBuffers(1, &vbo_);
}

void BrushStrokes::draw() {
    draw(batches_);
}

void BrushStrokes::draw_one(std::size_t k) {
    if (one_[k].count) draw({one_[k]});
}

void BrushStrokes::draw(const std::vector<Batch>& batches) {
    const Functions& gl = ctx_.gl();
    begin();
    if (pipeline_ == BrushPipeline::Fixed) {
        // The book's way: the texture environment multiplies the fragment's colour by the
        // texture (an alpha texture: alpha only).
        gl.Enable(GL_TEXTURE_2D);
        gl.TexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
    }
    for (const Batch& b : batches) {
        gl.BindTexture(GL_TEXTURE_2D, textures_[b.texture]);
        gl.DrawArrays(GL_TRIANGLES, b.first, b.count);
    }
    end();
}

void BrushStrokes::begin() {
    ctx_.make_current();
    const Functions& gl = ctx_.gl();
    gl.GetIntegerv(GL_CURRENT_PROGRAM, &saved_program_);
    gl.GetIntegerv(GL_VERTEX_ARRAY_BINDING, &saved_vao_);
    gl.ActiveTexture(GL_TEXTURE0);
    if (pipeline_ == BrushPipeline::Shader) {
        program_->use();
    } else {
        // The fixed-function transform: the projection maps window coordinates to clip space.
        gl.UseProgram(0);
        const float W = float(width_), H = float(height_);
        const float window_to_clip[16] = {2 / W, 0, 0, 0, 0,  2 / H, 0,  0,
                                          0,     0, 2, 0, -1, -1,    -1, 1};
        gl.MatrixMode(GL_PROJECTION);
        gl.LoadMatrixf(window_to_clip);
        gl.MatrixMode(GL_MODELVIEW);
        gl.LoadIdentity();
    }
    gl.BindVertexArray(vao_);
}

void BrushStrokes::end() {
    const Functions& gl = ctx_.gl();
    gl.BindTexture(GL_TEXTURE_2D, 0);
    if (pipeline_ == BrushPipeline::Fixed) {
        gl.Disable(GL_TEXTURE_2D);
        gl.MatrixMode(GL_PROJECTION);
        gl.LoadIdentity();
        gl.MatrixMode(GL_MODELVIEW);
    }
    gl.BindVertexArray(GLuint(saved_vao_));
    gl.UseProgram(GLuint(saved_program_));
    ctx_.check();
}

} // namespace aa::gl
