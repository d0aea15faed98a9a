// texture_brush — antialiased points and lines drawn with alpha textures (book section 10.5).
//
// The opaque triangles are drawn first. Then every point is a quad centred on it and every line
// a rectangle of its width centred on and aligned with its segment (with its end caps), each
// textured with an ALPHA brush: a prefiltered image of the shape, made by filtering it
// (reference/brush.h: the exact box-filtered coverage at the texture's resolution, or a
// Gaussian-filtered one), mipmapped. GL_MODULATE multiplies the primitive's colour by the
// texture, and blending puts the result onto what is there: GL_SRC_ALPHA with
// GL_ONE_MINUS_SRC_ALPHA (over) or GL_ONE (add), depth test on and depth mask off. The texture
// filter is the reconstruction filter: nearest, linear or trilinear, with or without mipmaps;
// it works while the texture's size and the primitive's size on screen are close.
#pragma once

#include "gl/brush_strokes.h"
#include "gl/context.h"
#include "gl/framebuffer.h"
#include "gl/scene_renderer.h"
#include "image/image.h"
#include "reference/brush.h" // BrushShape: the brush is an input of the technique
#include "scene/scene.h"

#include <cstddef>
#include <vector>

namespace aa::texture_brush {

enum class Blend { Over, Add };

struct Settings {
    ref::BrushShape brush = ref::BrushShape::Disc;
    int brush_size = 64;  // texels of level 0 (a power of two with mipmaps)
    int supersample = 1;  // texels per pixel the brush is filtered for (1 or 2)
    gl::BrushFilter filter = gl::BrushFilter::Trilinear;
    bool mipmaps = true;
    Blend blend = Blend::Over;
    gl::BrushPipeline pipeline = gl::BrushPipeline::Shader;
    bool reverse = false; // the lines and points in reverse order
    int threads = 0;      // for filtering the brushes on the CPU (0: all cores)
};

// The size of point and line a brush of `brush_size` texels matches (one texel a pixel).
inline double matched_size_px(const Settings& s) {
    return 0.5 * s.brush_size / s.supersample;
}

class Technique {
  public:
    // Makes the brushes the scene needs, uploads them and the quads. Throws BadInput when the
    // brush exceeds GL_MAX_TEXTURE_SIZE.
    Technique(gl::Context& ctx, const Scene& scene, const Settings& s);

    Image frame();
    // Stroke k alone on transparent black, the alpha channel taking the fragment's alpha
    // (GL_ONE, GL_ZERO): its summed alpha over the colour's is the stroke's summed coverage.
    Image stroke_alone(std::size_t k);

    std::size_t strokes() const { return sources_.size(); }
    std::size_t source(std::size_t k) const { return sources_[k]; } // its scene index
    const Scene& triangles() const { return triangles_; }           // the opaque part
    std::size_t quads() const { return drawer_.vertex_count() / 6; }
    int textures() const;       // brush textures made (the point brush, one per cap kind used)
    int levels() const;         // mipmap levels of each (1 without mipmaps)
    int max_texture_size() const { return max_texture_; }

  private:
    gl::Context& ctx_;
    Settings s_;
    int max_texture_ = 0;
    Scene triangles_;
    std::vector<std::size_t> sources_;     // filled with strokes_ (declared first for that)
    std::vector<gl::BrushStroke> strokes_; // window space, in draw order
    gl::BrushSet brushes_;
    gl::SceneRenderer opaque_;
    gl::BrushStrokes drawer_;
    gl::Framebuffer target_;
};

Image render(gl::Context& ctx, const Scene& scene, const Settings& s);

} // namespace aa::texture_brush
