#include "geometry/depth_order.h"

#include "core/errors.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>
#include <string>

namespace aa::geom {
namespace {

// Overlaps smaller than this (px^2) are shapes touching along an edge or at a corner, up to
// rounding: a mesh's neighbours must not constrain each other.
constexpr double kMinOverlapArea = 1e-9;

std::vector<glm::dvec2> outline(const WindowPrimitive& w) {
    if (w.shape == WindowPrimitive::Shape::Polygon) return {w.polygon.begin(), w.polygon.end()};
    const glm::dvec2 c = w.center;
    const double r = w.radius;
    return {c + glm::dvec2(-r, -r), c + glm::dvec2(r, -r), c + glm::dvec2(r, r),
            c + glm::dvec2(-r, r)};
}

// The part of convex polygon a inside convex counter-clockwise polygon b (Sutherland-Hodgman).
std::vector<glm::dvec2> intersect(std::vector<glm::dvec2> a, const std::vector<glm::dvec2>& b) {
    const std::size_t n = b.size();
    for (std::size_t k = 0; k < n && !a.empty(); ++k) {
        const glm::dvec2 p = b[k], d = b[(k + 1) % n] - p;
        auto side = [&](const glm::dvec2& v) { return d.x * (v.y - p.y) - d.y * (v.x - p.x); };
        std::vector<glm::dvec2> out;
        for (std::size_t i = 0; i < a.size(); ++i) {
            const glm::dvec2 u = a[i], v = a[(i + 1) % a.size()];
            const double su = side(u), sv = side(v);
            if (su >= 0) out.push_back(u);
            if ((su >= 0) != (sv >= 0)) out.push_back(u + (v - u) * (su / (su - sv)));
        }
        a = std::move(out);
    }
    return a;
}

enum class Front { None, First, Second };

// Which of primitives a (earlier) and b is in front where they overlap.
Front in_front(const WindowPrimitive& a, const WindowPrimitive& b, bool& crosses) {
    crosses = false;
    std::vector<glm::dvec2> pa = outline(a), pb = outline(b);
    if (signed_area(pa) < 0) std::reverse(pa.begin(), pa.end());
    if (signed_area(pb) < 0) std::reverse(pb.begin(), pb.end());
    const std::vector<glm::dvec2> overlap = intersect(pa, pb);
    if (overlap.size() < 3 || std::abs(signed_area(overlap)) <= kMinOverlapArea) return Front::None;
    double lo = INFINITY, hi = -INFINITY;
    glm::dvec2 centroid(0.0);
    for (const glm::dvec2& v : overlap) {
        const double d = a.depth.at(v.x, v.y) - b.depth.at(v.x, v.y); // < 0: a nearer
        lo = std::min(lo, d), hi = std::max(hi, d);
        centroid += v;
    }
    if (hi <= kDepthTie) return Front::First; // a nearer or tied: GL_LESS keeps the earlier
    if (lo > kDepthTie) return Front::Second;
    crosses = true;
    centroid /= double(overlap.size());
    return a.depth.at(centroid.x, centroid.y) <= b.depth.at(centroid.x, centroid.y) ? Front::First
                                                                                    : Front::Second;
}

// Pairs of primitives whose bounding boxes overlap, each once (a grid of cells; a pair is
// taken in the cell holding the lower-left corner of the boxes' intersection).
void for_each_box_pair(const std::vector<Bounds>& boxes, int width, int height,
                       const std::function<void(std::size_t, std::size_t)>& visit) {
    constexpr double kCell = 32.0;
    const int cols = std::max(1, int(std::ceil(width / kCell))),
              rows = std::max(1, int(std::ceil(height / kCell)));
    std::vector<std::vector<std::size_t>> cells(std::size_t(cols) * rows);
    auto cell_x = [&](double x) { return clamp_index(std::floor(x / kCell), 0, cols - 1); };
    auto cell_y = [&](double y) { return clamp_index(std::floor(y / kCell), 0, rows - 1); };
    for (std::size_t p = 0; p < boxes.size(); ++p)
        for (int cy = cell_y(boxes[p].ymin); cy <= cell_y(boxes[p].ymax); ++cy)
            for (int cx = cell_x(boxes[p].xmin); cx <= cell_x(boxes[p].xmax); ++cx)
                cells[std::size_t(cy) * cols + cx].push_back(p);
    for (int cy = 0; cy < rows; ++cy)
        for (int cx = 0; cx < cols; ++cx) {
            const auto& list = cells[std::size_t(cy) * cols + cx];
            for (std::size_t i = 0; i < list.size(); ++i)
                for (std::size_t k = i + 1; k < list.size(); ++k) {
                    const Bounds &a = boxes[list[i]], &b = boxes[list[k]];
                    if (a.xmax < b.xmin || b.xmax < a.xmin || a.ymax < b.ymin || b.ymax < a.ymin)
                        continue;
                    if (cell_x(std::max(a.xmin, b.xmin)) != cx ||
                        cell_y(std::max(a.ymin, b.ymin)) != cy)
                        continue; // the pair's home is another cell
                    visit(list[i], list[k]);
                }
        }
}

} // namespace

DepthOrder front_to_back_order(const WindowScene& scene) {
    refuse_parts(scene, "front-to-back order");
    DepthOrder order;
    const std::size_t n = scene.primitives.size();
    if (!scene.depth_test) {
        for (std::size_t k = n; k-- > 0;)
            order.front_to_back.push_back(k);
        return order;
    }
    std::vector<Bounds> boxes;
    for (const auto& p : scene.primitives)
        boxes.push_back(bounds_of(p));
    std::vector<std::vector<std::size_t>> behind(n); // behind[a]: those a must precede
    std::vector<int> ahead_count(n, 0);
    for_each_box_pair(boxes, scene.width, scene.height, [&](std::size_t a, std::size_t b) {
        bool crosses = false;
        const Front f = in_front(scene.primitives[a], scene.primitives[b], crosses);
        if (f == Front::None) return;
        ++order.overlapping_pairs;
        order.interpenetrating_pairs += crosses;
        const std::size_t front = f == Front::First ? a : b, back = f == Front::First ? b : a;
        behind[front].push_back(back);
        ++ahead_count[back];
    });
    std::priority_queue<std::size_t, std::vector<std::size_t>, std::greater<>> ready;
    for (std::size_t p = 0; p < n; ++p)
        if (ahead_count[p] == 0) ready.push(p);
    while (!ready.empty()) {
        const std::size_t p = ready.top();
        ready.pop();
        order.front_to_back.push_back(p);
        for (std::size_t q : behind[p])
            if (--ahead_count[q] == 0) ready.push(q);
    }
    if (order.front_to_back.size() < n) {
        // Every primitive left has one in front of it that is left too: walk those to a cycle.
        std::vector<std::vector<std::size_t>> ahead(n);
        for (std::size_t p = 0; p < n; ++p)
            for (std::size_t q : behind[p])
                if (ahead_count[p] > 0 && ahead_count[q] > 0) ahead[q].push_back(p);
        std::size_t p = 0;
        while (ahead_count[p] == 0)
            ++p;
        std::vector<int> seen(n, -1);
        std::vector<std::size_t> walk;
        while (seen[p] < 0) {
            seen[p] = int(walk.size());
            walk.push_back(p);
            p = ahead[p].front();
        }
        std::string names;
        for (std::size_t k = std::size_t(seen[p]); k < walk.size(); ++k)
            names += "primitives[" + std::to_string(scene.primitives[walk[k]].source) + "] ";
        throw BadInput("cyclic overlap: " + names +
                       "lie each behind the next and the last behind the first, so no front-to-"
                       "back order exists (split one of them)");
    }
    return order;
}

} // namespace aa::geom
