// The procedural grating of reference/procedural.h drawn over the whole viewport: one
// triangle, its fragment shader evaluating 0.5 + 0.5 cos(k . p + phase) at the interpolated
// window position p. Without sample shading GL interpolates p at the pixel centre (one shading
// per pixel, even in a multisampled target); with GL_SAMPLE_SHADING and glMinSampleShading(1)
// at each sample's position (GL 4.5, 14.3.5.1): the two sides of the book's interior-aliasing
// warning, with the same shader.
#pragma once

#include "gl/fullscreen_pass.h"
#include "gl/shader.h"
#include "reference/procedural.h"

namespace aa::gl {

class Context;

class GratingSurface {
  public:
    GratingSurface(Context& ctx, const ref::Grating& grating);
    // Draws into the bound framebuffer over its viewport (`width` x `height` pixels).
    void draw(int width, int height);

  private:
    Context& ctx_;
    Program program_;
    FullscreenPass pass_;
};

} // namespace aa::gl
