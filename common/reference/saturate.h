// The saturate model: what a correct GL gives for the book's polygon antialiasing (section
// 10.6), drawing every primitive with its EXACT per-pixel coverage as fragment alpha, in the
// order given, into a target with destination alpha.
//
//   Saturate (the book): the target is cleared to (0, 0, 0, 0); each fragment (C.rgb, C.a x
//     area) is blended with (GL_SRC_ALPHA_SATURATE, GL_ONE): f = min(As, 1 - Ad),
//     rgb += f Cs, alpha += As; last the background is drawn as a window-filling polygon of
//     alpha 1 the same way (it fills what coverage is left, 1 - Ad). Primitives are expected
//     front to back: the first to reach a pixel owns its share.
//   Over (ordinary compositing, for the seam study): the target is cleared to the background;
//     each fragment is blended with (GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA) for colour and
//     (GL_ONE, GL_ONE_MINUS_SRC_ALPHA) for alpha (glBlendFuncSeparate), back to front.
//
// "area" is the primitive's own area in the pixel, whatever else covers it (a primitive knows
// nothing of the others): at overlaps the model is not render_exact, and the difference is the
// algorithm's own error (coverage assumed uncorrelated, and shares that saturate leaves to the
// first primitive). With quantize_bits = 8 every source value, blend result and destination
// value is rounded to the nearest n/255, as an RGBA8 target stores it (drivers may round the
// products differently by one step: compare with a tolerance of a step per blend).
//
// The per-primitive areas come from the reference's exact engine (reference/coverage.h), so
// this file adds only the order and the arithmetic of blending. No GL here.
#pragma once

#include "image/image.h"
#include "reference/reference.h"
#include "scene/scene.h"

namespace aa::ref {

enum class CoverageBlend { Saturate, Over };

struct SaturateOptions {
    CoverageBlend blend = CoverageBlend::Saturate;
    int quantize_bits = 8; // the target's bits per channel; 0: exact arithmetic, no rounding
    int threads = 0;       // as parallel_for's; the result is the same for any count
};

// Draws scene.primitives in their order (the caller sorts them). Ignores scene.depth_test.
Image render_saturate(const WindowScene& scene, const SaturateOptions& options = {});
Image render_saturate(const Scene& scene, const SaturateOptions& options = {});

// The exact area of primitive p alone inside pixel (i, j) (in [0, 1]).
double primitive_area(const WindowScene& scene, std::size_t p, int i, int j);

} // namespace aa::ref
