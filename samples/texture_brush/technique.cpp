// texture_brush's technique (book 10.5): points and lines as quads with alpha brush textures.
#include "texture_brush/technique.h"

#include "core/errors.h"
#include "gl/functions.h"

#include <algorithm>
#include <string>

namespace aa::texture_brush {
namespace {

// GL_MAX_TEXTURE_SIZE, refusing a brush above it.
int checked_max_texture_size(gl::Context& ctx, int brush_size) {
    const int max_texture = gl::max_texture_size(ctx);
    if (brush_size > max_texture)
        throw BadInput("--brush-size " + std::to_string(brush_size) +
                       " exceeds this driver's GL_MAX_TEXTURE_SIZE " + std::to_string(max_texture));
    return max_texture;
}

Scene opaque_part(const Scene& scene) {
    Scene triangles = scene;
    std::erase_if(triangles.primitives,
                  [](const Primitive& p) { return p.type != PrimitiveType::Triangle; });
    return triangles;
}

gl::BrushTexture to_texture(const std::vector<ref::BrushLevel>& levels) {
    gl::BrushTexture t;
    for (const ref::BrushLevel& l : levels) {
        t.sizes.push_back(l.size);
        t.levels.push_back(l.alpha);
    }
    return t;
}

// The brushes the scene needs, made by filtering their shape: the point brush, and a line-end
// brush per cap kind used.
gl::BrushSet make_brushes(const Scene& scene, const Settings& s) {
    gl::BrushSet set;
    set.supersample = s.supersample;
    bool points = false, caps[3] = {false, false, false};
    for (const Primitive& p : scene.primitives) {
        if (p.type == PrimitiveType::Point) points = true;
        if (p.type == PrimitiveType::Line) caps[int(p.caps)] = true;
    }
    if (points)
        set.point = to_texture(ref::brush_levels(s.brush, false, LineCap::Butt, s.brush_size,
                                                 s.mipmaps, s.threads, s.supersample));
    for (int c = 0; c < 3; ++c)
        if (caps[c])
            set.ends[c] = to_texture(ref::brush_levels(s.brush, true, LineCap(c), s.brush_size,
                                                       s.mipmaps, s.threads, s.supersample));
    return set;
}

} // namespace

Technique::Technique(gl::Context& ctx, const Scene& scene, const Settings& s)
    : ctx_(ctx), s_(s), max_texture_(checked_max_texture_size(ctx, s.brush_size)),
      triangles_(opaque_part(scene)),
      strokes_([&] {
          std::vector<gl::SceneStroke> in_window = gl::scene_strokes(scene);
          if (s.reverse) std::reverse(in_window.begin(), in_window.end());
          std::vector<gl::BrushStroke> strokes;
          for (const gl::SceneStroke& w : in_window) {
              strokes.push_back(w.brush);
              sources_.push_back(w.source);
          }
          return strokes;
      }()),
      brushes_(make_brushes(scene, s)), opaque_(ctx, triangles_),
      drawer_(ctx, strokes_, brushes_, s.filter, s.mipmaps, s.pipeline, scene.width,
              scene.height),
      target_(ctx, {.width = scene.width,
                    .height = scene.height,
                    .samples = 1,
                    .color = gl::ColorFormat::RGBA8,
                    .depth = true}) {}

// [technique]
Image Technique::frame() {
    const gl::Functions& gl = ctx_.gl();
    target_.bind();
    opaque_.clear();
    opaque_.draw(); // the opaque triangles first, writing depth

    // The brushes blended over them: depth-tested against the triangles, never hiding one
    // another.
    gl.Enable(GL_BLEND);
    gl.BlendFunc(GL_SRC_ALPHA, s_.blend == Blend::Add ? GL_ONE : GL_ONE_MINUS_SRC_ALPHA);
    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_LESS);
    gl.DepthMask(GL_FALSE);

    drawer_.begin(); // the quads' vertices (window coordinates) and texture unit 0
    if (drawer_.pipeline() == gl::BrushPipeline::Fixed) {
        gl.Enable(GL_TEXTURE_2D);
        // The fragment's colour is the quad's, its alpha times the brush's.
        gl.TexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
    } // (the shader pipeline's fragment shader computes the same product)
    for (const gl::BrushStrokes::Batch& b : drawer_.batches()) {
        // The point brush or a line-end brush, mipmapped, filtered as Settings::filter says.
        gl.BindTexture(GL_TEXTURE_2D, drawer_.texture(b.texture));
        gl.DrawArrays(GL_TRIANGLES, b.first, b.count); // its quads, in draw order
    }
    drawer_.end();

    gl.DepthMask(GL_TRUE);
    gl.Disable(GL_DEPTH_TEST);
    gl.Disable(GL_BLEND);
    ctx_.check();
    return target_.read_rgba();
}
// [/technique]

Image Technique::stroke_alone(std::size_t k) {
    const gl::Functions& gl = ctx_.gl();
    target_.bind();
    gl.ClearColor(0, 0, 0, 0);
    gl.ClearDepth(1);
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    gl.Enable(GL_BLEND);
    gl.BlendFuncSeparate(GL_SRC_ALPHA, s_.blend == Blend::Add ? GL_ONE : GL_ONE_MINUS_SRC_ALPHA,
                         GL_ONE, GL_ZERO);
    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_LESS);
    gl.DepthMask(GL_FALSE);
    drawer_.draw_one(k);
    gl.DepthMask(GL_TRUE);
    gl.Disable(GL_DEPTH_TEST);
    gl.Disable(GL_BLEND);
    ctx_.check();
    return target_.read_rgba();
}

int Technique::textures() const {
    int n = 0;
    for (const gl::BrushTexture* t :
         {&brushes_.point, &brushes_.ends[0], &brushes_.ends[1], &brushes_.ends[2]})
        n += !t->levels.empty();
    return n;
}

int Technique::levels() const {
    std::size_t n = 0;
    for (const gl::BrushTexture* t :
         {&brushes_.point, &brushes_.ends[0], &brushes_.ends[1], &brushes_.ends[2]})
        n = std::max(n, t->levels.size());
    return int(n);
}

Image render(gl::Context& ctx, const Scene& scene, const Settings& s) {
    return Technique(ctx, scene, s).frame();
}

} // namespace aa::texture_brush
