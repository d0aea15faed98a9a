// Object space -> window space, as GL's fixed pipeline does it, in double precision.
#include "geometry/window.h"

#include "core/errors.h"
#include "core/parallel.h"
// Allocation advice only (no geometry): a 100k-primitive output array on huge pages.
#include "core/huge_pages.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <glm/gtc/matrix_access.hpp>
#include <string>

namespace aa::geom {

ClipPlanes::ClipPlanes(const glm::dmat4& projection) {
    const glm::dvec4 z_row = glm::row(projection, 2), w_row = glm::row(projection, 3);
    near_row = w_row + z_row; // z + w >= 0
    far_row = w_row - z_row;  // w - z >= 0
}

void clip_polygon(const EyePolygon& in, const glm::dvec4& row, EyePolygon& out) {
    out.clear();
    const std::size_t n = in.size();
    for (std::size_t k = 0; k < n; ++k) {
        const glm::dvec4& a = in[k];
        const glm::dvec4& b = in[(k + 1) % n];
        const double da = glm::dot(row, a), db = glm::dot(row, b);
        if (da >= 0) out.push_back(a);
        if ((da >= 0) != (db >= 0)) out.push_back(a + (b - a) * (da / (da - db)));
    }
}

bool clip_segment(glm::dvec4& a, glm::dvec4& b, const glm::dvec4& row) {
    const double da = glm::dot(row, a), db = glm::dot(row, b);
    if (da < 0 && db < 0) return false;
    if (da < 0)
        a = a + (b - a) * (da / (da - db));
    else if (db < 0)
        b = b + (a - b) * (db / (db - da));
    return true;
}

glm::dvec3 Viewport::operator()(const glm::dvec4& eye_h) const {
    const glm::dvec3 e = glm::dvec3(eye_h) / eye_h.w;
    double x = e.x, y = e.y, z;
    if (proj.kind == Projection::Kind::Ortho) {
        z = (-e.z - proj.near) / (proj.far - proj.near);
    } else {
        const double to_near = proj.near / -e.z; // similar triangles
        x *= to_near, y *= to_near;
        z = proj.far * (e.z + proj.near) / ((proj.far - proj.near) * e.z);
    }
    return {(x - proj.left) * (width / (proj.right - proj.left)) + offset.x,
            (y - proj.bottom) * (height / (proj.top - proj.bottom)) + offset.y, z};
}

namespace {

bool finite(const glm::dvec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Buffers reused from one primitive to the next (to_window converts thousands).
struct Scratch {
    EyePolygon eye, near_clipped, clipped;
    std::vector<glm::dvec3> win;
};

// A clipped triangle: the window polygon, made counter-clockwise, with its depth plane.
bool triangle_to_window(const EyePolygon& eye, const ClipPlanes& planes, const Viewport& vp,
                        Scratch& s, WindowPrimitive& out) {
    clip_polygon(eye, planes.near_row, s.near_clipped);
    clip_polygon(s.near_clipped, planes.far_row, s.clipped);
    if (s.clipped.size() < 3) return false;
    std::vector<glm::dvec3>& win = s.win;
    win.clear();
    for (const auto& e : s.clipped) {
        win.push_back(vp(e));
        if (!finite(win.back())) return false; // only a singular model-view can get here
    }
    if (signed_area(win) < 0) std::reverse(win.begin(), win.end());
    out.shape = WindowPrimitive::Shape::Polygon;
    out.polygon.clear();
    for (const auto& v : win)
        out.polygon.push_back({v.x, v.y});
    out.depth = plane_through(win);
    return true;
}

// A clipped line: the rectangle of half-width w/2 on each side of the projected segment. Depth
// varies along the segment and is constant across it, as GL's wide lines interpolate it.
// Square caps: the rectangle reaches width/2 past each end. Round caps: the discs are left to
// the caller (round_cap_parts). The segment and width are kept in `out` for every cap.
bool line_to_window(glm::dvec4 a, glm::dvec4 b, double width, LineCap caps,
                    const ClipPlanes& planes, const Viewport& vp, WindowPrimitive& out) {
    if (!clip_segment(a, b, planes.near_row) || !clip_segment(a, b, planes.far_row)) return false;
    const glm::dvec3 p0 = vp(a), p1 = vp(b);
    if (!finite(p0) || !finite(p1)) return false;
    const glm::dvec2 d = glm::dvec2(p1) - glm::dvec2(p0);
    const double length = glm::length(d);
    if (length == 0) return false; // a zero-length ideal line has no area
    const glm::dvec2 along = d / length;
    const glm::dvec2 across = glm::dvec2(-along.y, along.x) * (0.5 * width);
    const glm::dvec2 s0(p0), s1(p1);
    out.shape = WindowPrimitive::Shape::Polygon;
    if (caps == LineCap::Square) {
        const glm::dvec2 reach = along * (0.5 * width);
        out.polygon = {s0 - reach - across, s1 + reach - across, s1 + reach + across,
                       s0 - reach + across};
    } else {
        out.polygon = {s0 - across, s1 - across, s1 + across, s0 + across}; // counter-clockwise
    }
    out.segment_a = s0;
    out.segment_b = s1;
    out.line_width = width;
    // z = z0 + (z1 - z0) * ((x, y) - p0) . along / length
    const double dz = (p1.z - p0.z) / length;
    out.depth.a = dz * along.x;
    out.depth.b = dz * along.y;
    out.depth.c = p0.z - out.depth.a * p0.x - out.depth.b * p0.y;
    return true;
}

// The two end discs of a round-capped line `line` (line_to_window's output): radius width/2,
// centred on the window endpoints, at the line's depth there (constant, as a point's).
void round_cap_parts(const WindowPrimitive& line, std::vector<WindowPrimitive>& out) {
    for (const glm::dvec2 end : {line.segment_a, line.segment_b}) {
        WindowPrimitive disc = line;
        disc.shape = WindowPrimitive::Shape::Disc;
        disc.polygon.clear();
        disc.center = end;
        disc.radius = 0.5 * line.line_width;
        disc.depth = {0.0, 0.0, line.depth.at(end.x, end.y)};
        disc.continues = true;
        out.push_back(std::move(disc));
    }
}

// A point: GL drops it when its centre is clipped; otherwise the disc of diameter `size`.
bool point_to_window(const glm::dvec4& c, double size, const ClipPlanes& planes, const Viewport& vp,
                     WindowPrimitive& out) {
    if (glm::dot(planes.near_row, c) < 0 || glm::dot(planes.far_row, c) < 0) return false;
    const glm::dvec3 p = vp(c);
    if (!finite(p)) return false;
    out.shape = WindowPrimitive::Shape::Disc;
    out.center = glm::dvec2(p);
    out.radius = 0.5 * size;
    out.depth = {0.0, 0.0, p.z};
    return true;
}

} // namespace

double signed_area(const std::vector<glm::dvec3>& poly) {
    double twice = 0;
    const std::size_t n = poly.size();
    for (std::size_t k = 0; k < n; ++k) {
        const auto& a = poly[k];
        const auto& b = poly[(k + 1) % n];
        twice += a.x * b.y - a.y * b.x;
    }
    return 0.5 * twice;
}

double signed_area(std::span<const glm::dvec2> poly) {
    double twice = 0;
    const std::size_t n = poly.size();
    if (n < 3) return 0;
    // Relative to the first vertex: keeps the products small for far-away polygons.
    for (std::size_t k = 1; k + 1 < n; ++k) {
        const glm::dvec2 a = poly[k] - poly[0], b = poly[k + 1] - poly[0];
        twice += a.x * b.y - a.y * b.x;
    }
    return 0.5 * twice;
}

DepthPlane plane_through(const std::vector<glm::dvec3>& poly) {
    // The vertices are coplanar in (x, y, z) window space; take the triple spanning the largest
    // area, which is the best-conditioned one. Zero area: a constant plane (it covers nothing).
    const std::size_t n = poly.size();
    double best = 0;
    glm::dvec3 normal(0.0);
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i + 1; j < n; ++j)
            for (std::size_t k = j + 1; k < n; ++k) {
                const glm::dvec3 nrm = glm::cross(poly[j] - poly[i], poly[k] - poly[i]);
                if (std::abs(nrm.z) > best) {
                    best = std::abs(nrm.z);
                    normal = nrm;
                }
            }
    DepthPlane plane;
    if (best == 0) {
        double z = 0;
        for (const auto& v : poly)
            z += v.z;
        plane.c = n ? z / double(n) : 0.0;
        return plane;
    }
    // normal . (p - p0) = 0  ->  z = z0 - (nx (x - x0) + ny (y - y0)) / nz
    plane.a = -normal.x / normal.z;
    plane.b = -normal.y / normal.z;
    plane.c = poly[0].z - plane.a * poly[0].x - plane.b * poly[0].y;
    return plane;
}

void refuse_parts(const WindowScene& scene, const char* model) {
    for (const WindowPrimitive& w : scene.primitives)
        if (w.continues)
            throw Unavailable(std::string(model) + ": primitives[" + std::to_string(w.source) +
                              "] has round caps (a union of a rectangle and two discs), which " +
                              "this model cannot treat as one shape");
}

WindowScene to_window(const Scene& scene, glm::dvec2 offset_px, double time, int threads) {
    WindowScene out;
    out.width = scene.width;
    out.height = scene.height;
    out.background = scene.background;
    out.depth_test = scene.depth_test;
    const ClipPlanes planes(scene.projection.matrix());
    const Viewport vp{scene.projection, scene.width, scene.height, offset_px};

    // Each primitive is converted on its own into its slot; the kept ones are then gathered in
    // scene order, so the result does not depend on the thread count. The slots are the
    // output's own array, compacted in place unless round caps add parts. Its resize()
    // writes nothing (WindowPrimitives): each slot is constructed by the thread converting
    // it, so the array's first writes and page faults (25 MB at 100k primitives) are shared
    // out. A serial resize, as before, kept the loop at 11-14 ms on 2 threads against
    // 13 ms on 1 (100k triangles, fresh processes); constructed in the loop, 8 ms.
    const std::size_t n = scene.primitives.size();
    WindowPrimitives& slots = out.primitives;
    slots.reserve(n);
    advise_huge_pages(slots.data(), n * sizeof(WindowPrimitive));
    slots.resize(n);
    std::vector<std::uint8_t> kept(n, 0);
    constexpr std::size_t kChunk = 256;
    const int chunks = int((n + kChunk - 1) / kChunk);
    // Round caps' discs, per chunk in scene order (rare: no per-primitive list).
    std::vector<std::vector<WindowPrimitive>> more_parts(static_cast<std::size_t>(chunks));
    parallel_for(
        chunks,
        [&](int chunk) {
            Scratch s;
            for (std::size_t k = chunk * kChunk; k < std::min(n, (chunk + 1) * kChunk); ++k) {
                const Primitive& prim = scene.primitives[k];
                EyePolygon& eye = s.eye;
                eye.clear();
                for (const auto& v : prim.vertices)
                    eye.push_back(scene.modelview * glm::dvec4(prim.at_time(v, time), 1.0));
                WindowPrimitive& wp = *::new (static_cast<void*>(&slots[k])) WindowPrimitive{};
                switch (prim.type) {
                case PrimitiveType::Triangle:
                    kept[k] = triangle_to_window(eye, planes, vp, s, wp);
                    break;
                case PrimitiveType::Line:
                    kept[k] = line_to_window(eye[0], eye[1], prim.width, prim.caps, planes, vp, wp);
                    break;
                case PrimitiveType::Point:
                    kept[k] = point_to_window(eye[0], prim.size, planes, vp, wp);
                    break;
                }
                wp.color = prim.color;
                wp.source = k;
                if (kept[k] && prim.type == PrimitiveType::Line && prim.caps == LineCap::Round)
                    round_cap_parts(wp, more_parts[std::size_t(chunk)]);
            }
        },
        threads);
    const bool any_parts = std::any_of(more_parts.begin(), more_parts.end(),
                                       [](const auto& parts) { return !parts.empty(); });
    if (!any_parts) { // the common case: drop the clipped-away ones, keeping the order
        std::size_t to = 0;
        for (std::size_t k = 0; k < n; ++k)
            if (kept[k]) {
                if (to != k) slots[to] = std::move(slots[k]);
                ++to;
            }
        slots.resize(to);
        return out;
    }
    WindowPrimitives all = std::move(slots);
    slots = {};
    slots.reserve(n);
    std::vector<std::size_t> next_part(static_cast<std::size_t>(chunks), 0);
    for (std::size_t k = 0; k < n; ++k) {
        if (!kept[k]) continue;
        slots.push_back(std::move(all[k]));
        std::vector<WindowPrimitive>& parts = more_parts[k / kChunk];
        for (std::size_t& p = next_part[k / kChunk]; p < parts.size() && parts[p].source == k; ++p)
            slots.push_back(std::move(parts[p]));
    }
    return out;
}

} // namespace aa::geom
