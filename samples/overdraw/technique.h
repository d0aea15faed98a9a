// overdraw — supersampling by overdrawing (book section 10.2.1), as a library.
//
// The scene is rendered once into a window K times larger in each direction, then filtered
// down to the final size in GL: a texture pass in which each output pixel averages the K x K
// supersamples it covers (box) or a wider, weighted neighbourhood (tent, Gaussian). The
// supersamples sit on a regular grid, so the remaining aliasing is regular too.
#pragma once

#include "gl/context.h"
#include "gl/framebuffer.h"
#include "gl/fullscreen_pass.h"
#include "gl/scene_renderer.h"
#include "gl/shader.h"
#include "image/image.h"
#include "patterns/filter.h"
#include "scene/scene.h"

#include <glm/glm.hpp>

namespace aa::overdraw {

struct Settings {
    int factor = 4;                // K: supersamples per pixel per axis
    Filter filter = Filter::box(); // the reconstruction filter
};

// The big window: (W + 2A) K x (H + 2A) K pixels, A = s.filter.apron_px() extra output pixels
// on every side, so the filter's reach stays inside it.
glm::ivec2 big_window_size(const Scene& scene, const Settings& s);

// Set up once (the big target, the scene's vertices scaled for it, the filter pass), then
// frame() as often as wanted. The context must stay current and outlive the technique.
class Technique {
  public:
    Technique(gl::Context& ctx, const Scene& scene, const Settings& s);
    // One frame: the scene drawn K x larger, filtered down; read back as float RGBA.
    Image frame();

    int apron() const { return apron_; }

  private:
    gl::FramebufferConfig big_target(const Scene& scene) const;

    gl::Context& ctx_;
    int factor_, apron_;
    Scene big_scene_;
    Projection widened_;
    gl::SceneRenderer renderer_;
    gl::Framebuffer big_, result_;
    gl::Program downsample_;
    gl::FullscreenPass pass_;
};

// Technique(ctx, scene, s).frame().
Image render(gl::Context& ctx, const Scene& scene, const Settings& s);

} // namespace aa::overdraw
