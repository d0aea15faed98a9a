// A multisample resolve in a shader: every sample of a pixel and of its neighbours within the
// reconstruction filter's reach, read with texelFetch from a multisample colour texture and
// weighted by the filter (patterns/filter.h, its GLSL generated from the one definition) at the
// sample's offset from the pixel centre, then divided by the weights. glBlitFramebuffer can
// only average a pixel's own samples (a box); this resolves with a tent or a Gaussian too.
//
// A filter wider than a pixel reads the samples of pixels beyond the output's border, so the
// multisampled target must hold `apron` more pixels on every side (Filter::apron_px), drawn
// with a view widened by as much (scene/jitter.h, widened_projection).
#pragma once

#include "gl/framebuffer.h"
#include "gl/fullscreen_pass.h"
#include "gl/shader.h"
#include "image/image.h"
#include "patterns/filter.h"

#include <glm/glm.hpp>
#include <string>
#include <vector>

namespace aa::gl {

class Context;

class ShaderResolve {
  public:
    // `positions`: the multisampled target's sample positions (sample_positions()), at least
    // one; the result is a width x height RGBA32F target (the weighted sum is not rounded).
    ShaderResolve(Context& ctx, const Filter& filter, const std::vector<glm::vec2>& positions,
                  int width, int height);

    // Resolves `msaa` (a multisampled target with a colour texture, width + 2A by height + 2A)
    // into the float target, and reads it back.
    void resolve(const Framebuffer& msaa);
    Image read() { return result_.read_rgba(); }
    int apron() const { return apron_; }

    // The fragment shader (for tests and for reading).
    static std::string fragment_shader(const Filter& filter, int sample_count);

  private:
    Context& ctx_;
    int apron_;
    Program program_;
    Framebuffer result_;
    FullscreenPass pass_;
};

} // namespace aa::gl
