// Brush textures and brush shapes (brush.h), from render_exact and render_filtered: the
// textures are the suite's own exact coverage, sampled at the texture's resolution.
#include "reference/brush.h"

#include "core/errors.h"
#include "patterns/filter.h"
#include "reference/reference.h"
#include "scene/build.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace aa::ref {
namespace {

const glm::dvec4 kInk{1, 1, 1, 1}, kHole{0, 0, 0, 1};

Primitive triangle(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c, glm::dvec4 colour = kInk) {
    return build::triangle({a, 0}, {b, 0}, {c, 0}, colour);
}

Primitive disc(glm::dvec2 c, double diameter, glm::dvec4 colour = kInk) {
    return build::point({c, 0}, diameter, colour);
}

// The axis-aligned rectangle [x0, x1] x [y0, y1] as two counter-clockwise triangles.
void rectangle(std::vector<Primitive>& out, double x0, double y0, double x1, double y1) {
    out.push_back(triangle({x0, y0}, {x1, y0}, {x1, y1}));
    out.push_back(triangle({x0, y0}, {x1, y1}, {x0, y1}));
}

// The five-pointed star's inner radius over its outer one: the regular {5/2} star polygon's.
const double kStarInner = std::sin(std::numbers::pi / 10) / std::sin(7 * std::numbers::pi / 10);
constexpr double kRingInner = 0.3; // the ring's inner radius, in brush units (outer: 1/2)

// A scene of n x m pixels whose projection makes primitive coordinates window pixels offset
// by (x0, y0): the pixel (i, j) of the result is window pixel (x0 + i, y0 + j).
Scene window_scene(int x0, int y0, int w, int h, std::vector<Primitive> prims) {
    Scene s = build::pixel_scene("brush", w, h, {0, 0, 0, 1});
    s.projection = {
        Projection::Kind::Ortho, double(x0), double(x0 + w), double(y0), double(y0 + h), -1, 1};
    s.primitives = std::move(prims);
    return s;
}

} // namespace

const char* brush_name(BrushShape b) {
    return kBrushNames[int(b)];
}

bool brush_from_name(const std::string& name, BrushShape& out) {
    for (int k = 0; k < int(std::size(kBrushNames)); ++k)
        if (name == kBrushNames[k]) {
            out = BrushShape(k);
            return true;
        }
    return false;
}

double BrushLevel::sum() const {
    double s = 0;
    for (float a : alpha)
        s += a;
    return s;
}

std::vector<Primitive> point_shape(BrushShape shape, glm::dvec2 c, double unit) {
    std::vector<Primitive> out;
    switch (shape) {
    case BrushShape::Disc:
    case BrushShape::Gaussian:
        out.push_back(disc(c, unit));
        break;
    case BrushShape::Square:
        rectangle(out, c.x - 0.5 * unit, c.y - 0.5 * unit, c.x + 0.5 * unit, c.y + 0.5 * unit);
        break;
    case BrushShape::Star: {
        // Ten triangles from the centre: outer point k, inner notch k, outer point k + 1.
        const double R = 0.5 * unit, r = kStarInner * R;
        auto at = [&](int k, double radius) {
            const double t = std::numbers::pi / 2 + k * std::numbers::pi / 5;
            return c + radius * glm::dvec2(std::cos(t), std::sin(t));
        };
        for (int k = 0; k < 10; k += 2) {
            out.push_back(triangle(c, at(k, R), at(k + 1, r)));
            out.push_back(triangle(c, at(k + 1, r), at(k + 2, R)));
        }
        break;
    }
    case BrushShape::Ring:
        out.push_back(disc(c, unit));
        out.push_back(disc(c, 2 * kRingInner * unit, kHole));
        break;
    }
    return out;
}

std::vector<Primitive> line_end_shape(LineCap cap, glm::dvec2 c, double unit, double reach) {
    std::vector<Primitive> out;
    const double half = 0.5 * unit;
    const double start = cap == LineCap::Square ? c.x - half : c.x;
    rectangle(out, start, c.y - half, reach, c.y + half);
    if (cap == LineCap::Round) out.push_back(disc(c, unit));
    return out;
}

double shape_area(BrushShape shape) {
    switch (shape) {
    case BrushShape::Disc:
    case BrushShape::Gaussian:
        return std::numbers::pi / 4;
    case BrushShape::Square:
        return 1.0;
    case BrushShape::Star: // ten triangles of sides R and r at 36 degrees
        return 10 * 0.5 * 0.5 * (kStarInner * 0.5) * std::sin(std::numbers::pi / 5);
    case BrushShape::Ring:
        return std::numbers::pi * (0.25 - kRingInner * kRingInner);
    }
    return 0;
}

std::vector<BrushLevel> brush_levels(BrushShape shape, bool line, LineCap cap, int n, bool mipmaps,
                                     int threads, int supersample) {
    if (supersample != 1 && supersample != 2)
        throw BadInput("supersample " + std::to_string(supersample) + ": 1 or 2");
    if (n < 2) throw BadInput("brush size " + std::to_string(n) + ": at least 2 texels");
    if (mipmaps && (n & (n - 1)))
        throw BadInput("brush size " + std::to_string(n) +
                       ": mipmapped brushes need a power of two (each level half the last)");
    std::vector<BrushLevel> levels;
    const bool gaussian = shape == BrushShape::Gaussian;
    for (int size = n; size >= 1; size /= 2) {
        // Brush units: the texture spans [-1, 1], so one unit is size / 2 texels.
        const double unit = 0.5 * size;
        const glm::dvec2 centre(unit, unit);
        Scene s = window_scene(0, 0, size, size,
                               line ? line_end_shape(cap, centre, unit, size + 8.0 * supersample)
                                    : point_shape(shape, centre, unit));
        const double k = supersample;
        Image im =
            gaussian ? render_filtered(s, Filter::gaussian(1.5 * k, 0.5 * k), {.threads = threads})
            : supersample > 1
                ? render_filtered(s, Filter{FilterKind::Box, 0.5 * k, 0.0}, {.threads = threads})
                : render_exact(s, {.threads = threads}).image;
        BrushLevel level;
        level.size = size;
        level.alpha.resize(std::size_t(size) * size);
        for (int j = 0; j < size; ++j)
            for (int i = 0; i < size; ++i)
                level.alpha[std::size_t(j) * size + i] = std::clamp(im.at(i, j).r, 0.0f, 1.0f);
        levels.push_back(std::move(level));
        if (!mipmaps) break;
    }
    return levels;
}

ShapeCoverage point_shape_coverage(BrushShape shape, glm::dvec2 centre, double size, int width,
                                   int height) {
    ShapeCoverage out;
    const double reach = 0.5 * size + 1; // the shape lies within size / 2 of its centre
    const int x0 = std::max(0, int(std::floor(centre.x - reach)));
    const int y0 = std::max(0, int(std::floor(centre.y - reach)));
    const int x1 = std::min(width, int(std::ceil(centre.x + reach)));
    const int y1 = std::min(height, int(std::ceil(centre.y + reach)));
    if (!(x1 > x0 && y1 > y0)) return out;
    out.x0 = x0;
    out.y0 = y0;
    out.w = x1 - x0;
    out.h = y1 - y0;
    const Scene s = window_scene(x0, y0, out.w, out.h, point_shape(shape, centre, size));
    const Image im = render_exact(s, {.threads = 1}).image;
    out.coverage.resize(std::size_t(out.w) * out.h);
    for (int j = 0; j < out.h; ++j)
        for (int i = 0; i < out.w; ++i)
            out.coverage[std::size_t(j) * out.w + i] = im.at(i, j).r;
    return out;
}

} // namespace aa::ref
