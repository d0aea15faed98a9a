// A soft-edged round sprite drawn over the whole viewport, for multisample's coverage demos:
// its fragment shader gives colour (1, 1, 1, alpha) with alpha falling linearly from 1 to 0
// across a soft band around a circle, evaluated at the interpolated window position (the pixel
// centre without sample shading), and, in the mask variant, writes gl_SampleMask[0] = mask
// (GLSL 4.00): the shader-side sample mask, against glSampleMaski's API-side one.
#pragma once

#include "gl/fullscreen_pass.h"
#include "gl/shader.h"

#include <glm/glm.hpp>
#include <optional>

namespace aa::gl {

class Context;

struct Sprite {
    glm::dvec2 centre{0.0};
    double radius = 1.0; // where alpha is 1/2
    double soft = 1.0;   // width of the band over which alpha goes from 1 to 0
    // alpha at window position p: clamp((radius - |p - centre|) / soft + 1/2, 0, 1)
    double alpha(glm::dvec2 p) const;
};

class SpriteSurface {
  public:
    // `mask`: written to gl_SampleMask[0] by every fragment; none: the shader writes no mask.
    SpriteSurface(Context& ctx, const Sprite& sprite, std::optional<unsigned> mask);
    void draw(int width, int height);

  private:
    Context& ctx_;
    Program program_;
    FullscreenPass pass_;
};

} // namespace aa::gl
