// The software reference: what an ideal renderer shows for a Scene, computed exactly.
//
// Three questions, three renderers, one window-space geometry:
//   render_exact     the EXACT area of every primitive's visible part in every pixel (box
//                    filter, area sampling): the image antialiasing converges to.
//   render_emulated  what a correct GL produces by POINT SAMPLING at given sample positions
//                    (accumulation passes or multisampling), fill rule and vertex snapping
//                    included: the image a given sample pattern should give.
//   render_filtered  weighted area sampling with a reconstruction filter wider than a pixel
//                    (tent, Gaussian): the limit of filter-weighted jittered accumulation.
// No GL anywhere: this is the independent side of every comparison.
#pragma once

#include "geometry/window.h"
#include "image/image.h"
#include "patterns/filter.h"
#include "patterns/weighted_sample.h"
#include "scene/scene.h"

#include <cstddef>
#include <cstdint>
#include <glm/glm.hpp>
#include <span>
#include <vector>

namespace aa::ref {

// ---- Window-space geometry ---------------------------------------------------------------

// The window transform (object -> eye -> near/far clipping -> viewport), its depth planes and
// primitives live in geometry/window.h, a module of their own that the GL side uses too and
// tests/test_geometry.cpp checks by itself; the reference keeps their names.
using geom::DepthPlane;
using geom::to_window;
using geom::WindowPolygon;
using geom::WindowPrimitive;
using geom::WindowPrimitives;
using geom::WindowScene;

// ---- Exact area sampling --------------------------------------------------------------------

struct ExactOptions {
    int threads = 0; // 0: aa::default_thread_count()
    double time = 0.0;
    glm::dvec2 offset_px{0.0, 0.0};
};

struct ExactStats {
    std::size_t slow_pixels = 0; // pixels that needed the exact per-pixel integration
    // Pixels whose visible parts were computed (not span-filled), and the parts found in them
    // (a primitive or the background each): the work of the exact stage, which grows with how
    // many primitives share a pixel, not only with the number of edge pixels.
    std::size_t worked_pixels = 0, worked_parts = 0;
};

struct ExactResult {
    Image image;
    // One byte per pixel (index y * width + x, row 0 = bottom). 1 = "edge": some colour's
    // visible area in the pixel is strictly between 0 and 1, so the pixel's value depends on
    // partial coverage. Areas of primitives with equal colours (and the background) are pooled
    // first, so the inner diagonal of a one-colour quad is not an edge.
    std::vector<std::uint8_t> edge_mask;
    ExactStats stats;
};

// For each pixel: sum over primitives of (visible area x colour) + uncovered area x background.
// Painter's order (later on top) or, with scene.depth_test, GL_LESS on each primitive's depth
// plane (earlier wins ties; depths within 1e-12 count as ties). Exact up to double
// rounding: independent computations agree to 1e-14 per pixel (triangles, painter and depth)
// and 1e-11 (discs and lines, limited by the check's quadrature); the image stores floats.
// The result is bit-identical for every thread count.
ExactResult render_exact(const Scene& scene, const ExactOptions& options = {});
ExactResult render_exact(const WindowScene& scene, int threads = 0);

// The same computation for one pixel, in double: areas[k] is the visible area of
// scene.primitives[k] in pixel (i, j), areas.back() the uncovered area (the background's).
std::vector<double> pixel_areas(const WindowScene& scene, int i, int j);

// ---- Point-sampling emulation of GL -------------------------------------------------------

using Sample = WeightedSample; // patterns/weighted_sample.h: one type for patterns and reference

// Which edges own the samples lying exactly on them (window coordinates, y up), named as
// D3D's "top-left" is: a sample on a non-horizontal edge counts if the edge is on the named x
// side of the primitive (TopLeft: a LEFT edge, the interior to its right); on a horizontal
// edge, if the edge is on the named y side (TopLeft: a TOP edge, the interior below it).
// Mirroring a scene left-right swaps Left and Right, top-bottom swaps Top and Bottom. Measured
// (gl::probe_fill_rule) on Mesa 22.3: llvmpipe bottom-left everywhere; softpipe bottom-right in
// FBOs and EGL's window, top-right in OSMesa's (whose rows it stores top-down).
enum class FillRule { TopLeft, BottomLeft, TopRight, BottomRight };

enum class Geometry {
    Jittered, // accumulation: geometry moved by (0.5, 0.5) - position, sampled at pixel centres
    Fixed     // multisampling: geometry fixed, sampled at pixel + position
};

struct EmulateOptions {
    FillRule fill_rule = FillRule::TopLeft;
    // Window positions snap to 1/2^bits pixel, rounding to nearest (llvmpipe: 8); 0 = no
    // snapping (softpipe's float rasterizer). Samples set it from the driver's measured value
    // (gl::probe_snap_bits), never from this default.
    int subpixel_bits = 8;
    // When > 0, overrides subpixel_bits: positions snap to 1/subpixel_scale pixel. Overdraw by a
    // factor K snaps to 1/(2^bits K) of the final pixel, K not necessarily a power of two.
    double subpixel_scale = 0.0;
    Geometry geometry = Geometry::Jittered;
    int pass_quantization_bits = 0; // 8: each sample's colour rounded as an RGBA8 buffer does
    int threads = 0;
};

// pixel(i, j) = sum_k weight_k * colour seen at sample k (see Geometry) at time_k.
Image render_emulated(const Scene& scene, std::span<const Sample> samples,
                      const EmulateOptions& options = {});

// ---- Filtered area sampling -----------------------------------------------------------------

struct FilteredOptions {
    int threads = 0;
    double time = 0.0;
    // Gauss-Legendre points per slab for the filter-weighted integrals (see filtered.cpp for
    // the error this leaves: exact for tents over polygons, < 1e-12 per pixel measured
    // otherwise at 8).
    int quadrature_points = 8;
};

// pixel(i, j) = integral over the plane of filter(x - centre) * scene colour(x), divided by the
// filter's integral; the scene continues outside the window. Box (radius 0.5) gives
// render_exact's image exactly.
Image render_filtered(const Scene& scene, const Filter& filter,
                      const FilteredOptions& options = {});

// ---- Closed forms shared with the tests ---------------------------------------------------

// Antiderivative of the filter's one-axis profile: integral of filter.eval1 over [-radius, d].
double filter_integral1(const Filter& filter, double d);

} // namespace aa::ref
