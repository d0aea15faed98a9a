// motion_blur — motion blur with the accumulation buffer (book section 10.7.1).
//
// The scene is drawn once per time sample t_k of the shutter, each frame added into the
// accumulation buffer with its time weight w_k: the buffer holds a weighted average of N point
// samples in time, a box filter for equal weights. StaticOpt picks how much is redrawn:
//   None     the whole scene every time sample (the plain method), at the sample's spatial
//            offset if it has one: accum_jitter's loop with the sample's time
//   Accum    the book's three steps: glAccum(GL_LOAD, 1) of the static scene, the moving
//            objects drawn on black and accumulated with w_k, GL_RETURN. Right only where the
//            moving objects pass over black: elsewhere their colour is added to the static one
//            (and under the depth test static parts in front of them are ignored).
//   Restore  the static colour and depth drawn once into an FBO and copied back (a blit)
//            before the moving objects of each time sample are drawn with the depth test.
// The optimisations draw the static scene once, at the pixel centres: they take time samples
// at the centre only (positions other than (0.5, 0.5) are refused).
#pragma once

#include "gl/accumulator.h"
#include "image/image.h"
#include "patterns/weighted_sample.h"
#include "scene/scene.h"

#include <memory>
#include <span>
#include <string>
#include <vector>

namespace aa::gl {
class Context;
class Framebuffer;
class SceneRenderer;
} // namespace aa::gl

namespace aa::motion_blur {

enum class StaticOpt { None, Accum, Restore };
// "none", "accum", "restore"; BadInput naming --static-opt otherwise.
StaticOpt parse_static_opt(const std::string& name);
std::string to_string(StaticOpt opt);

// N time samples of a box shutter at the pixel centre: t_k = (k + 0.5) / N, weight the slab's
// width (the reference's ShutterWeights::box gives the same numbers).
std::vector<WeightedSample> box_time_samples(int n);

struct Settings {
    // .time the shutter time in [0, 1], .weight the accumulation weight, .position the spatial
    // offset (StaticOpt::None only).
    std::vector<WeightedSample> time_samples = box_time_samples(8);
    StaticOpt static_opt = StaticOpt::None;
    gl::AccumPath accum = gl::AccumPath::Auto;
};

// The time loop into an accumulator the caller holds (of the scene's size): what a timing
// loop calls, ending its frame with accum.flush() instead of the read-back.
class TimeLoop {
  public:
    // Uploads what `opt` draws of `scene`.
    TimeLoop(gl::Context& ctx, const Scene& scene, StaticOpt opt, gl::Accumulator& accum);
    ~TimeLoop();
    TimeLoop(const TimeLoop&) = delete;
    TimeLoop& operator=(const TimeLoop&) = delete;

    // One blurred frame's sum: accum is reset and holds the weighted sum afterwards
    // (accum.result() is glAccum(GL_RETURN, 1)).
    void accumulate(std::span<const WeightedSample> samples);

    StaticOpt opt() const { return opt_; }

  private:
    void restore_static();

    gl::Context& ctx_;
    Scene scene_; // without its primitives: the projection and the window
    StaticOpt opt_;
    gl::Accumulator& accum_;
    std::unique_ptr<gl::SceneRenderer> full_, static_, moving_;
    std::unique_ptr<gl::Framebuffer> saved_; // Restore only
};

class Technique {
  public:
    // The accumulator (s.accum; Auto takes a float path unless the context has an accumulation
    // buffer of the scene's size) and the time loop.
    Technique(gl::Context& ctx, const Scene& scene, const Settings& s);

    // One blurred frame, returned.
    Image frame();

    gl::AccumPath accum_path() const { return accum_.path(); } // never Auto
    const std::vector<WeightedSample>& time_samples() const { return settings_.time_samples; }

  private:
    Settings settings_;
    gl::Accumulator accum_;
    TimeLoop loop_;
};

// Technique(ctx, scene, s).frame().
Image render(gl::Context& ctx, const Scene& scene, const Settings& s);

} // namespace aa::motion_blur
