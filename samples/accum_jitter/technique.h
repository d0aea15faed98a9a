// accum_jitter — supersampling with the accumulation buffer (book section 10.2.2).
//
// The scene is drawn once per sample of the pattern. Before each pass the projection is
// jittered so that pixel (i, j), which GL samples at its centre, sees the scene at
// (i + px, j + py); the pass is then added into the accumulation buffer with the filter's
// weight for that sample. After N passes the buffer holds the filtered image.
//
// The loop itself (accumulate_jittered) is shared: multisample's --passes jitters whole
// multisampled passes with it, motion_blur jitters its time samples with it.
#pragma once

#include "gl/accumulator.h"
#include "gl/scene_renderer.h"
#include "image/image.h"
#include "patterns/weighted_sample.h"
#include "scene/scene.h"

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

namespace aa::gl {
class Context;
}

namespace aa::accum_jitter {

struct Settings {
    int samples = 8;              // passes: a count the pattern has (pattern_counts)
    std::string pattern = "book"; // patterns/patterns.h
    std::uint64_t seed = 1;       // of the seeded patterns (jittered, rooks)
    std::string filter = "box";   // box, tent or gaussian: the passes' weights
    gl::AccumPath accum = gl::AccumPath::Auto;
};

// The settings' passes: the pattern's positions, weighted by the filter.
std::vector<WeightedSample> weighted_passes(const Settings& s);

// One pass of a jittered loop: clear, then draw the scene with `jittered` (its projection moved
// by the sample's sub-pixel shift) into the framebuffer bound for drawing, the accumulator's
// pass target. `sample` gives the pass its shutter time, if it has one.
using DrawPass = std::function<void(const glm::dmat4& jittered, const WeightedSample& sample)>;

// The book's loop: clear the accumulation buffer; for each weighted sample jitter the
// projection (scene/jitter.h), draw the pass and accumulate it with the sample's weight. The
// sum stays in `accum`: accum.result() is glAccum(GL_RETURN, 1), accum.flush() ends a timed
// frame without the read-back.
void accumulate_jittered(gl::Accumulator& accum, const Scene& scene,
                         std::span<const WeightedSample> samples, const DrawPass& draw);

class Technique {
  public:
    // Uploads the scene and makes the accumulator (s.accum; Auto takes the ladder of
    // gl/accumulator.h). The context must have the scene's size (and, for Legacy, an
    // accumulation buffer).
    Technique(gl::Context& ctx, const Scene& scene, const Settings& s);

    // One frame: N jittered passes accumulated, then returned.
    Image frame();

    gl::AccumPath accum_path() const { return accum_.path(); } // never Auto
    const std::vector<WeightedSample>& passes() const { return passes_; }

  private:
    Scene scene_;
    std::vector<WeightedSample> passes_;
    gl::SceneRenderer renderer_;
    gl::Accumulator accum_;
};

// Technique(ctx, scene, s).frame().
Image render(gl::Context& ctx, const Scene& scene, const Settings& s);

} // namespace aa::accum_jitter
