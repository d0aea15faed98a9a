// render_composited: each primitive's own exact coverage as alpha, blended in draw order
// (composite.h). The areas come from the exact engine (coverage.h) run on a scene holding the
// primitive alone (or it and the opaque triangles that may hide it): no second area code.
#include "reference/composite.h"

#include "core/errors.h"
#include "core/parallel.h"
#include "reference/coverage.h"
#include "reference/window_geometry.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>
#include <string>

namespace aa::ref {
namespace {

// Coverage this close to 0 or 1 is rounding noise of the integration (as exact.cpp's edge test).
constexpr double kCoverageTolerance = 1e-9;

// The beam's Gaussian is cut where its tail holds < 1e-12 of the integral (7 sigma: the
// two-sided tail is erfc(7 / sqrt 2) = 2.6e-12): below anything an image or a test sees.
constexpr double kBeamRadiusSigmas = 7.0;

// `add` sums contributions as integers of this quantum, so that the sum is exact and the same
// in any order (float or double addition is not associative). 2^-40 ~ 9e-13 per contribution
// is far below a float's resolution near 1 (6e-8); int64 holds 2^23 full contributions per
// pixel.
constexpr double kAddQuantum = 1.0 / 1099511627776.0; // 2^-40

bool is_triangle(const Scene& source, const WindowPrimitive& w) {
    return source.primitives[w.source].type == PrimitiveType::Triangle;
}

// The pixel box [x0, x0 + w) x [y0, y0 + h) of bounds grown by `margin`, clipped to the window.
void set_box(Footprint& f, const Bounds& b, double margin, int width, int height) {
    const double xmin = b.xmin - margin, xmax = b.xmax + margin;
    const double ymin = b.ymin - margin, ymax = b.ymax + margin;
    if (!(xmax > 0) || !(ymax > 0) || !(xmin < width) || !(ymin < height)) return;
    f.x0 = clamp_index(std::floor(xmin), 0, width - 1);
    f.y0 = clamp_index(std::floor(ymin), 0, height - 1);
    const int x1 = clamp_index(std::ceil(xmax) - 1, 0, width - 1);
    const int y1 = clamp_index(std::ceil(ymax) - 1, 0, height - 1);
    f.w = x1 - f.x0 + 1;
    f.h = y1 - f.y0 + 1;
    f.coverage.assign(std::size_t(f.w) * f.h, 0.0);
}

// The ideal segment and width of a line (to_window keeps them in every part of it), and how
// far the beam reaches past each end (beam_extension).
struct Segment {
    glm::dvec2 a, b;
    double width;
};
Segment segment_of(const WindowPrimitive& w) {
    return {w.segment_a, w.segment_b, w.line_width};
}

// The beam model's caps: the beam is swept along the segment lengthened by this much at each
// end, so that its summed intensity (width x swept length) equals the area model's area:
// butt 0, square width/2 (w (L + w)), round pi width/8 (w L + pi w^2 / 4). A swept Gaussian's
// ends are round and soft whatever the cap: only the energy, not the shape, tells them apart.
double beam_extension(LineCap caps, double width) {
    switch (caps) {
    case LineCap::Butt:
        return 0.0;
    case LineCap::Square:
        return 0.5 * width;
    case LineCap::Round:
        return std::numbers::pi * width / 8.0;
    }
    return 0.0;
}

// One source's parts in a WindowScene: [first, first + count) (count > 1 for round caps).
struct Parts {
    const WindowPrimitive* first;
    std::size_t count;
    std::span<const WindowPrimitive> all() const { return {first, count}; }
};

Bounds bounds_of(std::span<const WindowPrimitive> parts) {
    Bounds b{INFINITY, -INFINITY, INFINITY, -INFINITY};
    for (const WindowPrimitive& w : parts) {
        const Bounds c = ref::bounds_of(w);
        b = {std::min(b.xmin, c.xmin), std::max(b.xmax, c.xmax), std::min(b.ymin, c.ymin),
             std::max(b.ymax, c.ymax)};
    }
    return b;
}

bool is_empty(const WindowPrimitive& w) {
    return w.shape == WindowPrimitive::Shape::Disc ? !(w.radius > 0)
                                                   : !(signed_area(w.polygon) > 0);
}

// The opaque triangles that may hide `w` under the depth test: those whose bounds meet its box.
std::vector<const WindowPrimitive*> occluders(const WindowScene& scene, const Scene& source,
                                              const Footprint& f) {
    std::vector<const WindowPrimitive*> out;
    for (const WindowPrimitive& t : scene.primitives) {
        if (!is_triangle(source, t)) continue;
        const Bounds b = bounds_of(t);
        if (b.xmax > f.x0 && b.xmin < f.x0 + f.w && b.ymax > f.y0 && b.ymin < f.y0 + f.h)
            out.push_back(&t);
    }
    return out;
}

// Area model: the exact area of the union of `parts` in each pixel of the box, from the exact
// engine on a scene of the occluders (earlier, so they win depth ties as GL_LESS lets them) and
// the parts last: the visible areas of the parts are disjoint, so their sum is the union's.
void area_footprint(const WindowScene& scene, std::span<const WindowPrimitive> parts,
                    const std::vector<const WindowPrimitive*>& hide, Footprint& f) {
    WindowScene sub;
    sub.width = scene.width;
    sub.height = scene.height;
    sub.depth_test = !hide.empty();
    for (const WindowPrimitive* t : hide)
        sub.primitives.push_back(*t);
    const int self = int(sub.primitives.size()); // the parts are self, self + 1, ...
    for (const WindowPrimitive& w : parts)
        sub.primitives.push_back(w);
    const detail::Coverage coverage(sub, f.x0, f.x0 + f.w, f.y0, f.y0 + f.h);
    detail::RowScratch rs;
    detail::PixelScratch ps;
    detail::VisibleParts visible;
    for (int j = f.y0; j < f.y0 + f.h; ++j) {
        coverage.classify_row(j, rs);
        for (int x = 0; x < f.w; ++x) {
            double& out = f.coverage[std::size_t(j - f.y0) * f.w + x];
            const int sole = coverage.sole_cover(x, rs);
            if (sole != coverage.kNeedsWork) {
                out = sole >= self ? 1.0 : 0.0;
                continue;
            }
            coverage.visible(x, j, rs, nullptr, ps, visible);
            out = 0;
            for (std::size_t k = 0; k < visible.who.size(); ++k)
                if (visible.who[k] >= self) out += visible.values[k];
        }
    }
}

// Whether `w` is nearer than every triangle of `hide` holding window point p (GL_LESS; the
// triangles were drawn first, so they win ties).
bool in_front_of_all(const WindowPrimitive& w, glm::dvec2 p,
                     const std::vector<const WindowPrimitive*>& hide) {
    const double z = w.depth.at(p.x, p.y);
    for (const WindowPrimitive* t : hide) {
        const auto& poly = t->polygon;
        bool inside = poly.size() >= 3;
        for (std::size_t k = 0; k < poly.size() && inside; ++k) {
            const glm::dvec2 e = poly[(k + 1) % poly.size()] - poly[k], d = p - poly[k];
            inside = e.x * d.y - e.y * d.x >= 0; // counter-clockwise: inside is on the left
        }
        if (inside && !(z < t->depth.at(p.x, p.y) - kDepthTie)) return false;
    }
    return true;
}

// Beam model: the intensity at each pixel centre; hidden centres (depth test against the
// opaque triangles, sampled at the centre as the beam itself is) get 0.
void beam_footprint(const Scene& source, const WindowPrimitive& w,
                    const std::vector<const WindowPrimitive*>& hide, Footprint& f) {
    const Primitive& p = source.primitives[w.source];
    const bool is_line = p.type == PrimitiveType::Line;
    Segment s = is_line ? segment_of(w) : Segment{};
    if (is_line && p.caps != LineCap::Butt) {
        const glm::dvec2 reach = glm::normalize(s.b - s.a) * beam_extension(p.caps, s.width);
        s.a -= reach;
        s.b += reach;
    }
    for (int j = f.y0; j < f.y0 + f.h; ++j)
        for (int i = f.x0; i < f.x0 + f.w; ++i) {
            const glm::dvec2 c(i + 0.5, j + 0.5);
            if (!hide.empty() && !in_front_of_all(w, c, hide)) continue;
            f.coverage[std::size_t(j - f.y0) * f.w + (i - f.x0)] =
                is_line ? beam_line(c, s.a, s.b, s.width) : beam_point(c, w.center, 2 * w.radius);
        }
}

glm::dvec4 blend_over(glm::dvec4 dst, glm::dvec4 colour, double a) {
    const glm::dvec4 src(glm::dvec3(colour), a); // the fragment's alpha is coverage x alpha
    return a * src + (1 - a) * dst;
}

} // namespace

const char* blend_name(Blend b) {
    return b == Blend::Over ? "over" : "add";
}
const char* line_model_name(LineModel m) {
    return m == LineModel::Area ? "area" : "beam";
}

double Footprint::sum() const {
    double s = 0;
    for (double c : coverage)
        s += c;
    return s;
}

// ---- The beam's profile -------------------------------------------------------------------

double beam_sigma_line(double width) {
    return std::sqrt((width * width + 1.0) / 12.0);
}
double beam_sigma_point(double size) {
    return std::sqrt(size * size / 16.0 + 1.0 / 12.0);
}

double beam_line(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b, double width) {
    const double sigma = beam_sigma_line(width);
    const double length = glm::length(b - a);
    if (!(length > 0)) return 0.0;
    const glm::dvec2 along = (b - a) / length;
    const double s = glm::dot(p - a, along);                    // position along the segment
    const double d = along.x * (p - a).y - along.y * (p - a).x; // distance across it
    // The spot (a 2-D Gaussian of integral `width` per unit length) swept from a to b: across,
    // width x N(d; sigma); along, the part of the sweep within reach, Phi((L - s)/sigma) -
    // Phi(-s/sigma). Its integral over the plane is width x length.
    const double across = width * std::exp(-0.5 * d * d / (sigma * sigma)) /
                          (sigma * std::sqrt(2 * std::numbers::pi));
    const double k = 1.0 / (sigma * std::numbers::sqrt2);
    const double reach = 0.5 * (std::erf((length - s) * k) - std::erf(-s * k));
    return across * reach;
}

double beam_point(glm::dvec2 p, glm::dvec2 c, double size) {
    const double sigma = beam_sigma_point(size);
    const double area = std::numbers::pi * 0.25 * size * size;
    const glm::dvec2 d = p - c;
    return area * std::exp(-0.5 * glm::dot(d, d) / (sigma * sigma)) /
           (2 * std::numbers::pi * sigma * sigma);
}

double beam_ripple_bound(double sigma) {
    double sum = 0;
    for (int k = 1; k <= 8; ++k)
        sum += 2 * std::exp(-2 * std::numbers::pi * std::numbers::pi * sigma * sigma * k * k);
    return sum;
}

// ---- Footprints and compositing -------------------------------------------------------------

std::vector<Footprint> footprints(const WindowScene& scene, const Scene& source,
                                  const CompositeOptions& options) {
    // One entry per source: its first part and how many follow it.
    std::vector<Parts> composited;
    for (std::size_t k = 0; k < scene.primitives.size(); ++k) {
        const WindowPrimitive& w = scene.primitives[k];
        if (w.continues && !composited.empty() && composited.back().first->source == w.source)
            ++composited.back().count;
        else if (!(options.opaque_triangles && is_triangle(source, w)))
            composited.push_back({&w, 1});
    }
    const bool occlude = options.opaque_triangles && scene.depth_test;
    std::vector<Footprint> out(composited.size());
    parallel_for(
        int(composited.size()),
        [&](int k) {
            const Parts parts = composited[k];
            const WindowPrimitive& w = *parts.first;
            Footprint& f = out[k];
            f.source = w.source;
            if (std::all_of(parts.all().begin(), parts.all().end(), is_empty)) return;
            double margin = 0;
            if (options.model == LineModel::Beam && !is_triangle(source, w)) {
                const double sigma = w.shape == WindowPrimitive::Shape::Disc
                                         ? beam_sigma_point(2 * w.radius)
                                         : beam_sigma_line(segment_of(w).width);
                margin = kBeamRadiusSigmas * sigma;
            }
            set_box(f, bounds_of(parts.all()), margin, scene.width, scene.height);
            if (f.w == 0) return;
            const auto hide =
                occlude ? occluders(scene, source, f) : std::vector<const WindowPrimitive*>{};
            if (margin > 0)
                beam_footprint(source, w, hide, f);
            else
                area_footprint(scene, parts.all(), hide, f);
        },
        options.threads);
    return out;
}

CompositeResult render_composited(const Scene& scene, Blend mode, const CompositeOptions& options) {
    const WindowScene ws = to_window(scene, {0.0, 0.0}, 0.0, options.threads);
    return composite_footprints(scene, footprints(ws, scene, options), mode, options);
}

CompositeResult composite_footprints(const Scene& scene, std::vector<Footprint> prints, Blend mode,
                                     const CompositeOptions& options) {
    if (options.reverse) std::reverse(prints.begin(), prints.end());
    for (const Footprint& f : prints)
        if (f.source >= scene.primitives.size() || f.w < 0 || f.h < 0 ||
            f.coverage.size() != std::size_t(f.w) * std::size_t(f.h) ||
            (f.w > 0 && f.h > 0 &&
             (f.x0 < 0 || f.y0 < 0 || f.x0 + f.w > scene.width || f.y0 + f.h > scene.height)))
            throw BadInput("composite_footprints: footprint of primitives[" +
                           std::to_string(f.source) +
                           "] does not fit the scene (source, box or coverage size)");

    // What lies under the composited primitives.
    const std::size_t n = std::size_t(scene.width) * scene.height;
    std::vector<glm::dvec4> dst(n, scene.background);
    if (options.opaque_triangles) {
        Image base;
        if (options.base) {
            base = *options.base;
        } else {
            Scene triangles = scene;
            std::erase_if(triangles.primitives,
                          [](const Primitive& p) { return p.type != PrimitiveType::Triangle; });
            base = render_exact(triangles, {.threads = options.threads}).image;
        }
        for (int j = 0; j < scene.height; ++j)
            for (int i = 0; i < scene.width; ++i)
                dst[std::size_t(j) * scene.width + i] = glm::dvec4(base.at(i, j));
    }

    CompositeResult result;
    result.edge_mask.assign(n, 0);
    result.overlap_mask.assign(n, 0);
    std::vector<std::uint8_t> touched(n, 0);
    auto for_each_pixel = [&](const Footprint& f, auto&& body) {
        for (int y = 0; y < f.h; ++y)
            for (int x = 0; x < f.w; ++x) {
                const double cov = std::min(1.0, f.coverage[std::size_t(y) * f.w + x]);
                if (!(cov > kCoverageTolerance)) continue;
                const std::size_t p = std::size_t(f.y0 + y) * scene.width + (f.x0 + x);
                body(p, cov);
            }
    };
    for (const Footprint& f : prints)
        for_each_pixel(f, [&](std::size_t p, double cov) {
            if (cov < 1 - kCoverageTolerance) result.edge_mask[p] = 1;
            if (touched[p]) result.overlap_mask[p] = 1;
            touched[p] = 1;
        });

    if (mode == Blend::Over) {
        for (const Footprint& f : prints) {
            const glm::dvec4 colour = scene.primitives[f.source].color;
            for_each_pixel(f, [&](std::size_t p, double cov) {
                dst[p] = blend_over(dst[p], colour, cov * colour.a);
            });
        }
    } else {
        // dst + sum of a x (rgb, a), clamped once at the end (for non-negative terms the same
        // as GL's clamp after every add), summed as integers: exact, order-free.
        std::vector<glm::i64vec4> sum(n, glm::i64vec4(0));
        for (const Footprint& f : prints) {
            const glm::dvec4 colour = scene.primitives[f.source].color;
            for_each_pixel(f, [&](std::size_t p, double cov) {
                const double a = cov * colour.a;
                const glm::dvec4 src(glm::dvec3(colour) * a, a * a);
                sum[p] += glm::i64vec4(glm::round(src / kAddQuantum));
            });
        }
        for (std::size_t p = 0; p < n; ++p)
            dst[p] = glm::min(dst[p] + glm::dvec4(sum[p]) * kAddQuantum, glm::dvec4(1.0));
    }

    result.image = Image(scene.width, scene.height);
    for (int j = 0; j < scene.height; ++j)
        for (int i = 0; i < scene.width; ++i)
            result.image.set(i, j, glm::vec4(dst[std::size_t(j) * scene.width + i]));
    return result;
}

} // namespace aa::ref
