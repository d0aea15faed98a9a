// Points and lines drawn as textured quads with an alpha brush texture (book 10.5), for the
// texture_brush sample and perf_targets.
//
// Texture coordinates put the brush's [-1, 1] (reference/brush.h: the shape fills the inner
// half) on [-s, s] pixels about the centre, s a point's size or a line's width. The quads
// reach 1.5 x max(2, 2s/T) pixels beyond the shape (the border, alpha 0, is sampled where they
// leave the texture): what the filtered rim, linear reconstruction and the next mipmap level
// need. A point is one quad centred on it. A line is up to three quads along the segment,
// centred on and aligned with it: the start cap (the line-end brush centred on the first
// endpoint, reaching w/2 into the line), the middle (s fixed at 3/4: the band's filtered
// cross-section, stretched), and the end cap (the brush mirrored); a line shorter than w gets
// the two caps only, each cut at the middle. The fragment's colour is the vertex colour with
// its alpha multiplied by the texture's (GL_MODULATE on an alpha texture).
//
// Two pipelines draw the same vertices: Fixed, glTexEnv(GL_MODULATE) with client arrays and the
// fixed-function transform (compatibility profile, the book's way), and Shader, the equivalent
// GLSL program. Input in WINDOW space as gl::Stroke (smooth_strokes.h), e.g. from
// scene_strokes(); lines are clipped to the window grown by their cap's reach, in double.
// Blending and depth state are the caller's.
#pragma once

#include "gl/smooth_strokes.h" // Stroke
#include "scene/scene.h"       // LineCap, Scene

#include <cstddef>
#include <memory>

namespace aa::geom {
struct WindowScene; // geometry/window.h
}
#include <span>
#include <vector>

namespace aa::gl {

class Context;
class Program;

enum class BrushPipeline { Fixed, Shader };
enum class BrushFilter { Nearest, Linear, Trilinear };

// One texture's levels, level 0 first (reference::BrushLevel's layout: n x n, row 0 bottom).
struct BrushTexture {
    std::vector<int> sizes;
    std::vector<std::vector<float>> levels;
};

struct BrushSet {
    BrushTexture point;   // for the points
    BrushTexture ends[3]; // for the lines, by LineCap (the ones the strokes use; others empty)
    // Texels per pixel the brushes are filtered for (reference::brush_levels' supersample): 2
    // draws them with a level-of-detail bias of -1, so a texel is half a pixel.
    int supersample = 1;
};

struct BrushStroke {
    Stroke stroke;
    LineCap caps = LineCap::Butt;
};

// A scene's lines and points in window space, in scene order (triangles left out), each with its
// scene index: geom::to_window's primitives (geometry/window.h: model-view, projection, clipping
// at near and far in eye space, division and the viewport, in double), the very segments the
// reference integrates, so that the quads surround them: a line's ends are its clipped window
// ends, their depth the line's there; a point whose centre is clipped, and a line of zero length
// in window space, are dropped.
struct SceneStroke {
    BrushStroke brush;
    std::size_t source = 0;
};
std::vector<SceneStroke> scene_strokes(const Scene& scene);
// The same from `window`, the scene's to_window (for callers that have it already).
std::vector<SceneStroke> scene_strokes(const Scene& scene, const geom::WindowScene& window);

class BrushStrokes {
  public:
    struct Batch {
        int texture; // 0: point brush, 1 + cap: line-end brush
        int first, count;
    };

    // mipmaps: upload every level of the textures and use a mipmapped minification filter
    // (Nearest: GL_NEAREST_MIPMAP_NEAREST, Linear: GL_LINEAR_MIPMAP_NEAREST, Trilinear:
    // GL_LINEAR_MIPMAP_LINEAR); without, level 0 alone with GL_NEAREST / GL_LINEAR (Trilinear
    // needs mipmaps). Throws Unavailable when the fixed-function entry points are missing.
    BrushStrokes(Context& ctx, std::span<const BrushStroke> strokes, const BrushSet& brushes,
                 BrushFilter filter, bool mipmaps, BrushPipeline pipeline, int width, int height);
    ~BrushStrokes();
    BrushStrokes(const BrushStrokes&) = delete;
    BrushStrokes& operator=(const BrushStrokes&) = delete;

    void draw();                  // every stroke, in order
    void draw_one(std::size_t k); // stroke k alone (nothing if it was clipped away)

    // draw() in its steps, for a caller that shows the texturing calls itself:
    //   begin(); [Fixed: glEnable(GL_TEXTURE_2D), glTexEnvi(GL_MODULATE)]; for each batch
    //   glBindTexture(texture(b.texture)) and glDrawArrays(GL_TRIANGLES, b.first, b.count); end().
    // begin() makes the pipeline current (Shader: the program; Fixed: no program and the
    // window-to-clip projection), with the quads' vertex array and texture unit 0; end() restores
    // the program, vertex array and matrices it found, and glDisable(GL_TEXTURE_2D).
    void begin();
    void end();
    const std::vector<Batch>& batches() const { return batches_; }
    unsigned texture(int k) const { return textures_[k]; }
    BrushPipeline pipeline() const { return pipeline_; }
    std::size_t size() const { return one_.size(); }
    std::size_t vertex_count() const { return vertices_; }

  private:
    void draw(const std::vector<Batch>& batches);

    Context& ctx_;
    BrushPipeline pipeline_;
    int width_, height_;
    std::unique_ptr<Program> program_;
    unsigned vao_ = 0, vbo_ = 0;
    unsigned textures_[4] = {0, 0, 0, 0};
    std::vector<Batch> batches_;
    std::vector<Batch> one_; // per stroke; count 0 when clipped away
    std::size_t vertices_ = 0;
    int saved_program_ = 0, saved_vao_ = 0; // begin()'s, for end()
};

} // namespace aa::gl
