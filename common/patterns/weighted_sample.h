// One sample of a pixel, the type every part of the suite passes around: the patterns make
// them (weighted_samples), the GL samples draw one pass per sample, and the reference's
// emulation renders the same list (ref::Sample is this type).
#pragma once

#include <glm/glm.hpp>

namespace aa {

struct WeightedSample {
    glm::dvec2 position{0.5, 0.5}; // pixel-relative; [0,1)^2 for a box, beyond for wide filters
    double weight = 1.0;           // accumulation scale; the weights of one pattern sum to 1
    double time = 0.0;             // shutter time in [0, 1] (motion blur)
};

} // namespace aa
