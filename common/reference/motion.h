// Motion blur in the reference (book 10.7): weights over the shutter, the time samples a
// technique takes of them, and the exact image integrated over the shutter.
//
// The shutter is t in [0, 1]; a primitive is where Primitive::at_time puts it. A weighting is a
// density w(t), normalised so that its integral over [0, 1] is 1:
//   box         w = 1                the plain average (the book's 1/n)
//   accelerate  w = 2 (1 - t)        weights decreasing over the samples: the object seems to
//                                    travel further in the later samples (the book)
//   decelerate  w = 2 t              increasing weights: it seems to slow down
//   a list      w piecewise constant, list[k] on [k/n, (k+1)/n], divided by the list's mean
#pragma once

#include "reference/reference.h"

#include <span>
#include <string>
#include <vector>

namespace aa::ref {

class ShutterWeights {
  public:
    static ShutterWeights box();
    static ShutterWeights accelerate();
    static ShutterWeights decelerate();
    // BadInput naming `what` (a flag, a field) when the list is empty, holds a non-finite or
    // negative number, or is all zeros (a density has none of these): "--time-weights: ...".
    static ShutterWeights steps(const std::vector<double>& weights, const std::string& what);
    // "box", "accelerate", "decelerate", or a comma-separated list of numbers.
    static ShutterWeights parse(const std::string& text, const std::string& what);

    // The integral of the normalised density over [a, b] (0 <= a <= b <= 1), in closed form.
    double integral(double a, double b) const;
    // "box", "accelerate", "decelerate" or "steps".
    std::string name() const;
    const std::vector<double>& steps() const { return steps_; } // normalised (mean 1)

  private:
    enum class Kind { Box, Accelerate, Decelerate, Steps };
    explicit ShutterWeights(Kind kind) : kind_(kind) {}
    Kind kind_;
    std::vector<double> steps_;
};

// The technique's N time samples: sample k at t_k = (k + 0.5) / N with the weight of its slab,
// the integral of w over [k/N, (k+1)/N] (for box 1/N; for the linear densities exactly
// w(t_k) / N). Positions: the pixel centre (0.5, 0.5), or positions[k] (size N) when given
// (one spatial offset per time sample). BadInput when n < 1 or the sizes differ.
std::vector<Sample> shutter_samples(int n, const ShutterWeights& weights,
                                    std::span<const glm::dvec2> positions = {});

// The scene whose shutter [0, 1] is the interval [start, start + length] of `scene`'s time
// (times beyond 1 continue the motion linearly: frame F of an animation whose motion per frame
// the scene gives is start = F): each moving vertex placed at Primitive::at_time(v, start),
// its rotation centre moved along with the translation, angle and translation scaled by
// `length`. at_time of the result at u equals at_time of the original at start + length u up
// to rounding. BadInput unless start and length are finite and length > 0.
Scene shutter_scene(const Scene& scene, double start, double length);

struct ShutterOptions {
    int threads = 0; // as ExactOptions
    // Equal slabs of the shutter in the quadrature. Midpoint rule: the image at each slab's
    // centre, weighted by the slab's integral of w. Second order in the slab width: a
    // pixel's value is piecewise smooth in t, with kinks where a vertex or edge crosses a
    // pixel boundary. Measured (tests/test_reference_motion.cpp, a square moving 12 px and a
    // wheel turning 60 degrees, against 1024 slabs): largest pixel error 2.6e-3 / 4.7e-3 at
    // 16 slabs, 6.5e-4 / 1.2e-3 at 32, 1.6e-4 / 2.9e-4 at 64: halving the slab width divides
    // it by 4. It grows with the motion per slab (pixels swept / slabs).
    int slabs = 64;
    glm::dvec2 offset_px{0.0, 0.0};
};

// The exact area-sampled image integrated over the shutter with weights w:
//   image(i, j) = integral over [0, 1] of w(t) render_exact(scene at t)(i, j) dt
// by the midpoint rule over options.slabs slabs. A scene without motion costs one
// render_exact. edge_mask marks the pixels that are edges at some slab's time or whose value
// changes over the shutter (the blurred ones). BadInput when slabs < 1.
ExactResult render_exact_over_shutter(const Scene& scene, const ShutterWeights& weights,
                                      const ShutterOptions& options = {});

} // namespace aa::ref
