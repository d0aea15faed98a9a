// Blending with coverage as alpha: what a perfect smooth-line / smooth-point GL computes (book
// 10.4), GL-free like the rest of the reference.
//
// render_exact answers "what is VISIBLE in each pixel": the area of every primitive's visible
// part. A smoothing GL never knows that: it draws each primitive on its own, turns the
// primitive's OWN coverage of the pixel into alpha and blends it onto what is already there.
// render_composited computes exactly that, with exact areas (coverage.h), so that the GL image
// can be judged against the method and not only against the ideal image. Where primitives
// cross or share an edge, render_composited and render_exact differ: that difference is the
// approximation the book describes (background leaking through a shared edge under `over`,
// double brightness at an `add` crossing).
//
// Caps (Primitive::caps): the area model covers the exact capped shape (the longer rectangle,
// or the union of the rectangle and the two end discs); the beam model sweeps its spot along
// the segment lengthened so that the summed intensity equals that area (composite.cpp,
// beam_extension): a Gaussian's ends are soft and round whatever the cap.
//
// Two line models (the book's two):
//   Area  the line is its width-wide rectangle (a point its disc); alpha = exact area of the
//         pixel inside it.
//   Beam  the line is a glowing stroke of a CRT beam; alpha = beam intensity at the pixel
//         CENTRE as a function of the distance to the ideal segment. The profile is a Gaussian
//         (see beam_sigma): a CRT spot is close to one, it is rotation-invariant (the beam
//         does not depend on the line's angle), separable along/across the line (closed-form
//         ends with erf), and its integral across the line is the width, so a long line's
//         summed intensity equals the area model's width x length. Sampling it at pixel
//         centres is NOT exact: the sum over the pixel grid of a Gaussian ripples with the
//         line's position by at most 2 exp(-2 pi^2 sigma^2) (Poisson summation): that ripple
//         is the beam model's "roping" (beam_ripple_bound).
#pragma once

#include "image/image.h"
#include "reference/reference.h"
#include "scene/scene.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace aa::ref {

// GL blending of a fragment with alpha a = coverage x colour alpha, colour c, onto dst:
//   Over  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA): dst = a c + (1 - a) dst
//   Add   glBlendFunc(GL_SRC_ALPHA, GL_ONE):                 dst = min(1, a c + dst)
// on all four channels (the alpha channel blends a with the same factors, as GL does).
enum class Blend { Over, Add };
enum class LineModel { Area, Beam };

const char* blend_name(Blend b);          // "over", "add"
const char* line_model_name(LineModel m); // "area", "beam"

// One primitive's coverage of the pixels it touches, before colour alpha and before clamping
// to 1: area in [0, 1] (Area), beam intensity >= 0 (Beam).
struct Footprint {
    std::size_t source = 0;       // index into Scene::primitives
    int x0 = 0, y0 = 0;           // lower-left pixel of the box (clipped to the window)
    int w = 0, h = 0;             // the box's size in pixels (0 x 0: nothing in the window)
    std::vector<double> coverage; // w * h, row-major from (x0, y0), row 0 = bottom

    double at(int i, int j) const { // window pixel (i, j); 0 outside the box
        if (i < x0 || j < y0 || i >= x0 + w || j >= y0 + h) return 0.0;
        return coverage[std::size_t(j - y0) * w + (i - x0)];
    }
    double sum() const; // summed coverage (a line: width x visible length, a point: its area)
};

struct CompositeOptions {
    LineModel model = LineModel::Area;
    bool reverse = false; // composite the primitives in reverse scene order
    // false: every primitive, triangles included, is composited with its coverage as alpha
    //        (GL_POLYGON_SMOOTH-style), onto the background.
    // true:  the triangles are opaque geometry drawn first (the book's "opaque objects
    //        first"), only lines and points are composited. With scene.depth_test a line's
    //        coverage is its part in front of the triangles (GL_LESS, depth mask off: lines
    //        never occlude one another).
    bool opaque_triangles = false;
    // With opaque_triangles: the image the lines are blended onto (e.g. the GL's own aliased
    // triangles, emulated); null: render_exact of the triangles alone (their ideal image).
    const Image* base = nullptr;
    int threads = 0; // 0: all cores; the result is the same for any count
};

struct CompositeResult {
    Image image;
    // 1 where some composited primitive's alpha lies strictly inside (0, 1): the pixels whose
    // value depends on partial coverage ("edge pixels", for edge RMSE).
    std::vector<std::uint8_t> edge_mask;
    // The pixels where two or more composited primitives have alpha > 0: where render_composited
    // and render_exact part ways (crossings, shared edges).
    std::vector<std::uint8_t> overlap_mask;
};

// The composited primitives' own coverage in window space, in scene order, one Footprint per
// source (a round-capped line's coverage is that of the union of its parts; occlusion by other
// primitives ignored, except by the opaque triangles of CompositeOptions::opaque_triangles
// under scene.depth_test); with opaque_triangles the triangles themselves are left out.
// `source` is the Scene the WindowScene came from (it tells lines from triangles).
std::vector<Footprint> footprints(const WindowScene& scene, const Scene& source,
                                  const CompositeOptions& options = {});

// The image a perfect smoothing GL produces: background (or the opaque base), then every
// composited primitive's footprint, alpha = min(1, coverage) x colour alpha, blended in draw
// order with `mode`. `add` is summed in a fixed order (ascending contribution per pixel), so it
// is bit-identical for either draw order, as the exact sum is; `over` depends on the order.
// = composite_footprints(scene, footprints(to_window(scene), scene, options), mode, options).
CompositeResult render_composited(const Scene& scene, Blend mode,
                                  const CompositeOptions& options = {});

// The compositing half of render_composited, for footprints the caller computed itself (a
// brush shape that is not the primitive's disc or rectangle): `prints` in draw order (reversed
// first when options.reverse), each one's colour that of scene.primitives[source]; the base
// as render_composited's (options.opaque_triangles, options.base); options.model is not used.
// BadInput when a footprint's source or box does not fit the scene.
CompositeResult composite_footprints(const Scene& scene, std::vector<Footprint> prints, Blend mode,
                                     const CompositeOptions& options = {});

// ---- The beam model's profile -------------------------------------------------------------

// The Gaussian's standard deviation for a line of this width: sigma^2 = (w^2 + 1) / 12, the
// variance across the line of the area model's image (the width-w box convolved with the
// one-pixel box of area sampling), so both models put the same energy at the same spread.
// Points: the disc of diameter s has variance s^2 / 16 per axis: sigma^2 = s^2 / 16 + 1 / 12.
double beam_sigma_line(double width);
double beam_sigma_point(double size);
// Beam intensity at window position p: line a-b of width w (the integral across it is w), or
// point at c of size s (the integral over the plane is its disc's area).
double beam_line(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b, double width);
double beam_point(glm::dvec2 p, glm::dvec2 c, double size);
// Relative bound on how much the pixel-centre sum of a unit Gaussian of this sigma, across
// one row or column, differs from its integral: sum over k >= 1 of 2 exp(-2 pi^2 sigma^2 k^2)
// (Poisson summation; the first term dominates).
double beam_ripple_bound(double sigma);

} // namespace aa::ref
