// Motion blur with the accumulation buffer (book 10.7.1): one frame per time sample, each added
// with its time weight, and the book's two ways of not redrawing the static scene every time.
//   None     every time sample draws the whole scene (at the sample's spatial offset, if any)
//   Accum    glAccum(GL_LOAD, 1) of the static scene; the moving part drawn on black at each
//            time sample and added with its weight (GL_ACCUM); GL_RETURN. Exact only where the
//            moving part passes over black (scene/motion_parts.h).
//   Restore  the static colour and depth drawn once into an FBO and blitted back before the
//            moving part of each time sample is drawn (with the scene's depth test).
// The optimisations draw the static scene once, at the pixel centres: they take time samples
// at the centre only (positions other than (0.5, 0.5) are refused).
#pragma once

#include "patterns/weighted_sample.h"
#include "scene/scene.h"

#include <memory>
#include <span>
#include <string>

namespace aa::gl {

class Accumulator;
class Context;
class Framebuffer;
class SceneRenderer;

enum class StaticOpt { None, Accum, Restore };
// "none", "accum", "restore"; BadInput naming --static-opt otherwise.
StaticOpt parse_static_opt(const std::string& name);
std::string to_string(StaticOpt opt);

class MotionBlur {
  public:
    // Uploads what `opt` draws of `scene`; `accum` (of the scene's size) receives the frames.
    MotionBlur(Context& ctx, const Scene& scene, StaticOpt opt, Accumulator& accum);
    ~MotionBlur();
    MotionBlur(const MotionBlur&) = delete;
    MotionBlur& operator=(const MotionBlur&) = delete;

    // One blurred frame: accum is reset and holds the weighted sum afterwards (read it with
    // accum.result(), or accum.flush() to end a timed frame). samples[k].time is the shutter
    // time, .weight the accumulation weight, .position the spatial offset (None only).
    void render(std::span<const WeightedSample> samples);

    StaticOpt opt() const { return opt_; }

  private:
    void restore_static();

    Context& ctx_;
    Scene scene_;
    StaticOpt opt_;
    Accumulator& accum_;
    std::unique_ptr<SceneRenderer> full_, static_, moving_;
    std::unique_ptr<Framebuffer> saved_; // Restore only
};

} // namespace aa::gl
