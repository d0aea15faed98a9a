// Texture brushes (book 10.5): alpha textures made by FILTERING a shape, never painted, and the
// exact coverage of the same shapes on screen. GL-free like the rest of the reference.
//
// A brush texture of n x n texels spans the square [-1, 1]^2 of "brush units". A point brush
// holds its shape inside the disc of diameter 1 (so a point of size s pixels is a quad of 2s
// pixels, and the texture matches the screen when s = n / 2: one texel per pixel). A line-end
// brush holds the end of a line of width 1 lying along +u from the endpoint at the centre: the
// band |v| <= 1/2 for u >= 0, and the cap for u < 0 (butt: nothing; square: the band from
// u = -1/2; round: the disc of diameter 1). Its columns with u >= 0 (the right half) are the
// filtered cross-section of the line itself, which the middle of a long line repeats.
//
// Texel (i, j) of a level holds the filter-weighted coverage of the shape around the texel's
// centre: with the box filter, the exact area of the shape inside the texel (render_exact), so
// every level is the 2 x 2 mean of the one above it (box filters nest) and the texture's sum
// is the shape's area in texels; with the Gaussian, render_filtered's value (pbrt's Gaussian,
// radius 1.5 texels, sigma 0.5), computed again at each level's own texels.
#pragma once

#include "scene/scene.h"

#include <glm/glm.hpp>
#include <string>
#include <vector>

namespace aa::ref {

// The --brush names. Disc and Gaussian are the same disc, box- and Gaussian-filtered; Square
// (side 1), Star (five points, outer radius 1/2) and Ring (radii 1/2 and 3/10) show the
// flexibility of the method for points; lines take Disc's box filter or Gaussian's filter.
enum class BrushShape { Disc, Gaussian, Square, Star, Ring };
const char* brush_name(BrushShape b); // "disc", "gaussian", ...
bool brush_from_name(const std::string& name, BrushShape& out);
inline constexpr const char* kBrushNames[] = {"disc", "gaussian", "square", "star", "ring"};

// One level of a brush texture: n x n alpha values in [0, 1], row 0 the bottom (t = 0),
// column 0 the left (s = 0).
struct BrushLevel {
    int size = 0;
    std::vector<float> alpha;
    float at(int i, int j) const { return alpha[std::size_t(j) * size + i]; }
    double sum() const;
};

// The point brush's shape drawn as scene primitives of colour white on black, in the window
// pixels of a scene of `width` x `height`: centred at `centre`, one brush unit = `unit`
// pixels (the ring's hole is a black disc drawn on top: painter's order makes the union).
std::vector<Primitive> point_shape(BrushShape shape, glm::dvec2 centre, double unit);
// The line end's shape likewise: endpoint at `centre`, the line along +x to `reach` pixels.
std::vector<Primitive> line_end_shape(LineCap cap, glm::dvec2 centre, double unit, double reach);
// The point shape's area in brush units^2 (disc pi/4, square 1, star, ring 0.16 pi).
double shape_area(BrushShape shape);

// The levels n, n/2, ..., 1 (n a power of two), or level 0 alone with mipmaps == false (then
// any n >= 2). Point brushes use `shape`; line-end brushes (line == true) use `cap` and take
// only the filter from `shape` (Gaussian, else box).
// supersample k (1 or 2): the filter is k texels wide (a box of k x k texels, the Gaussian
// scaled by k), so that a brush drawn at k texels per pixel (a level-of-detail bias of
// -log2 k) is filtered with the PIXEL's box and sampled k times finer than a pixel (the book's
// description of the brush: filtered, and finer than the screen). k = 1: the exact area of
// each texel.
std::vector<BrushLevel> brush_levels(BrushShape shape, bool line, LineCap cap, int n, bool mipmaps,
                                     int threads = 0, int supersample = 1);

// The exact coverage, per pixel of a w x h window, of a point brush's shape of `size` pixels
// (brush units of `size` pixels) centred at `centre`: the box around it, row-major from
// (x0, y0), row 0 the bottom. What a perfect brush of this shape puts on screen, for the
// composite the GL image is judged against (composite.h's Footprint).
struct ShapeCoverage {
    int x0 = 0, y0 = 0, w = 0, h = 0;
    std::vector<double> coverage;
};
ShapeCoverage point_shape_coverage(BrushShape shape, glm::dvec2 centre, double size, int width,
                                   int height);

} // namespace aa::ref
