// Faults injected into a rendered image, for aa_regress's own tests (the hidden, test-only
// flag --inject-fault KIND): each imitates a real driver or technique bug, applied to the
// image the technique wrote before any check, so the tests can show that every check fails
// with a message naming its metric and bound. Never used on a user's run.
#pragma once

#include "image/image.h"

#include <string>
#include <vector>

namespace aa::regress {

inline const std::vector<std::string> kFaults = {"half-pixel-shift", "wrong-blend", "missing-aa",
                                                 "flipped-rows", "double-gamma"};

// half-pixel-shift: resampled at (x - 1/2, y - 1/2) with bilinear weights (the mean of the
//   2 x 2 neighbours; borders clamped): a resolve or downsample that misses the texel centres.
// wrong-blend: every pixel blended halfway towards `background` (a blend factor of 1/2 where 1
//   was due: glBlendFunc with the wrong constant).
// missing-aa: replaced by `aliased` (the technique's one-sample image, --aliased-out).
// flipped-rows: rows in reverse order (a read-back stored top-down as bottom-up).
// double-gamma: RGB raised to 1/2.2 (an sRGB-style encode applied to already-encoded values).
// Throws BadInput for an unknown kind.
Image inject_fault(const std::string& kind, const Image& image, const Image& aliased,
                   glm::vec4 background);

} // namespace aa::regress
