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

// Window depth over the plane of a primitive: z = a x + b y + c (window x, y in pixels, z in
// [0, 1] as the depth buffer sees it). Affine in window space because perspective division
// keeps planes planar.
struct DepthPlane {
    double a = 0, b = 0, c = 0;
    double at(double x, double y) const { return a * x + b * y + c; }
};

// A primitive after transformation, clipping, division and viewport: a convex polygon
// (triangles, and the rectangles of wide lines) or a disc (points). A line with round caps is
// three parts: its butt rectangle, then the discs of diameter width at its two ends, each a
// WindowPrimitive of the same source with `continues` set.
struct WindowPrimitive {
    enum class Shape { Polygon, Disc };
    Shape shape = Shape::Polygon;
    std::vector<glm::dvec2> polygon; // convex, counter-clockwise (y up); may be degenerate
    glm::dvec2 center{0.0};          // disc centre
    double radius = 0.0;             // disc radius (half the point size)
    DepthPlane depth;
    glm::dvec4 color{1.0};
    std::size_t source = 0; // index into Scene::primitives
    bool continues = false; // another part of the previous primitive (same source): the
                            // primitive is the union of its parts
    // Lines (every part): the clipped window segment, without caps, and the line's width.
    glm::dvec2 segment_a{0.0}, segment_b{0.0};
    double line_width = 0.0;
};

struct WindowScene {
    int width = 0, height = 0;
    glm::dvec4 background{0.0, 0.0, 0.0, 1.0};
    bool depth_test = false;
    std::vector<WindowPrimitive> primitives; // painter's order (a clipped-away one is absent)
};

// Model-view, projection (glOrtho/glFrustum meaning), clipping against the near and far planes
// in homogeneous clip space, perspective division and the viewport transform to
// [0, width] x [0, height] (y up), window z in [0, 1]. `offset_px` is added to every window
// position afterwards (a jittered projection); `time` in [0, 1] moves each vertex to
// Primitive::at_time(v, time) in object space (its rotation, then its translation).
//   triangles -> the clipped convex polygon (counter-clockwise; zero-area ones kept)
//   lines     -> the clipped segment's width-wide rectangle; zero length -> dropped. Square
//                caps lengthen it by width/2 at each end; round caps add two discs (radius
//                width/2, centred on the window endpoints, depth the line's there) as
//                `continues` parts. Clipping at near/far cuts the segment first: the caps sit
//                on the clipped ends, as GL's would.
//   points    -> the size-wide disc; dropped when the centre lies outside near..far
// `threads` as parallel_for's (1: the calling thread only; 0: all cores); the result is the
// same for any count.
WindowScene to_window(const Scene& scene, glm::dvec2 offset_px = {0.0, 0.0}, double time = 0.0,
                      int threads = 1);

// ---- Exact area sampling --------------------------------------------------------------------

struct ExactOptions {
    int threads = 0; // 0: aa::default_thread_count()
    double time = 0.0;
    glm::dvec2 offset_px{0.0, 0.0};
};

struct ExactStats {
    std::size_t slow_pixels = 0; // pixels that needed the exact per-pixel integration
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
