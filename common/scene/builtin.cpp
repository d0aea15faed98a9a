#include "scene/builtin.h"

#include "scene/build.h"

#include "core/errors.h"

#include <cmath>
#include <numbers>

namespace aa {
namespace {

// splitmix64: tiny, well-mixed and identical everywhere.
struct SplitMix {
    std::uint64_t state;
    std::uint64_t next() {
        std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    double uniform() { return double(next() >> 11) * 0x1.0p-53; } // [0, 1)
};

using build::line;
using build::point;
using build::triangle;

Scene perspective_scene() {
    Scene s;
    s.name = "perspective";
    s.width = 192, s.height = 128;
    s.background = {0.02, 0.02, 0.05, 1.0};
    s.projection = {Projection::Kind::Frustum, -0.6, 0.6, -0.4, 0.4, 1.0, 40.0};
    // A checkerboard floor at y = -1 from z = -2 to z = -34, drawn far to near (painter's order).
    const int rows = 16, cols = 10;
    const double x0 = -5, x1 = 5, z0 = -34, z1 = -2;
    for (int r = 0; r < rows; ++r) {
        for (int c = 0; c < cols; ++c) {
            if ((r + c) % 2) continue;
            double xa = x0 + (x1 - x0) * c / cols, xb = x0 + (x1 - x0) * (c + 1) / cols;
            double za = z0 + (z1 - z0) * r / rows, zb = z0 + (z1 - z0) * (r + 1) / rows;
            glm::dvec4 col{0.9, 0.85, 0.7, 1.0};
            s.primitives.push_back(triangle({xa, -1, za}, {xb, -1, za}, {xb, -1, zb}, col));
            s.primitives.push_back(triangle({xa, -1, za}, {xb, -1, zb}, {xa, -1, zb}, col));
        }
    }
    // Upright slivers and a large tilted triangle in front.
    s.primitives.push_back(
        triangle({-2.0, -1, -8}, {-1.7, -1, -8}, {-1.2, 2.5, -9}, {0.9, 0.2, 0.1, 1}));
    s.primitives.push_back(
        triangle({1.0, -1, -6}, {1.05, -1, -6}, {2.2, 1.6, -7}, {0.2, 0.8, 0.3, 1}));
    s.primitives.push_back(
        triangle({-0.8, -0.6, -4}, {0.9, -0.2, -5}, {0.1, 0.9, -4.5}, {0.2, 0.4, 1.0, 1}));
    s.primitives.push_back(line({-2.5, 1.4, -6}, {2.5, 1.0, -6}, 1.5, {1, 1, 0.3, 1}));
    s.primitives.push_back(line({-2.0, -0.8, -5}, {-0.5, 1.2, -5}, 1.0, {0.3, 1, 1, 1}));
    s.primitives.push_back(point({1.6, 0.9, -5}, 5.0, {1, 0.5, 1, 1}));
    s.primitives.push_back(point({-1.6, 0.3, -5}, 2.5, {1, 1, 1, 1}));
    return s;
}

Scene wedges_scene() {
    Scene s;
    s.name = "wedges";
    s.width = 160, s.height = 120;
    s.background = {0.0, 0.0, 0.0, 1.0};
    s.projection = {Projection::Kind::Ortho, 0.0, 4.0, 0.0, 3.0, -1.0, 1.0};
    // A fan of thin wedges around (1.5, 1.5): the classic aliasing star.
    const glm::dvec3 c{1.5, 1.5, 0};
    const int n = 24;
    for (int k = 0; k < n; ++k) {
        double a0 = 2 * std::numbers::pi * k / n, a1 = a0 + 2 * std::numbers::pi / (3.0 * n);
        double r = 1.35;
        s.primitives.push_back(triangle(c, c + r * glm::dvec3(std::cos(a0), std::sin(a0), 0),
                                        c + r * glm::dvec3(std::cos(a1), std::sin(a1), 0),
                                        {1.0, 0.9, 0.6, 1.0}));
    }
    // Lines of growing width at several angles, and discs of several sizes.
    for (int k = 0; k < 5; ++k) {
        double y = 0.3 + 0.55 * k;
        s.primitives.push_back(
            line({3.0, y, 0}, {3.9, y + 0.18 * (k - 2), 0}, 1.0 + 0.5 * k, {0.4, 0.9, 1.0, 1.0}));
    }
    const double sizes[] = {1.5, 3.0, 6.0, 10.0};
    for (int k = 0; k < 4; ++k)
        s.primitives.push_back(
            point({2.75 + 0.0 * k, 0.35 + 0.7 * k, 0}, sizes[k], {1, 0.4, 0.3, 1}));
    return s;
}

Scene edge_scene() {
    Scene s;
    s.name = "edge";
    s.width = 32, s.height = 32;
    s.background = {0, 0, 0, 1};
    s.projection = {Projection::Kind::Ortho, 0, 32, 0, 32, -1, 1};
    s.primitives.push_back(triangle({2.3, 1.7, 0}, {30.1, 9.4, 0}, {9.6, 30.2, 0}, {1, 1, 1, 1}));
    return s;
}

} // namespace

Scene random_triangles_scene(int width, int height, int count, std::uint64_t seed,
                             double max_size_px) {
    Scene s;
    s.name = "random" + std::to_string(count);
    s.width = width, s.height = height;
    s.background = {0.05, 0.05, 0.05, 1.0};
    s.projection = {Projection::Kind::Ortho, 0.0, double(width), 0.0, double(height), -1, 1};
    SplitMix rng{seed};
    for (int k = 0; k < count; ++k) {
        glm::dvec3 c{rng.uniform() * width, rng.uniform() * height, 0};
        auto corner = [&] {
            return c + glm::dvec3((rng.uniform() - 0.5) * max_size_px,
                                  (rng.uniform() - 0.5) * max_size_px, 0);
        };
        glm::dvec3 a = corner(), b = corner(), d = corner();
        glm::dvec4 col{0.2 + 0.8 * rng.uniform(), 0.2 + 0.8 * rng.uniform(),
                       0.2 + 0.8 * rng.uniform(), 1.0};
        s.primitives.push_back(triangle(a, b, d, col));
    }
    return s;
}

std::vector<std::string> builtin_scene_names() {
    return {"perspective", "wedges", "random2000", "edge"};
}

Scene builtin_scene(const std::string& name) {
    if (name == "perspective") return perspective_scene();
    if (name == "wedges") return wedges_scene();
    if (name == "random2000") return random_triangles_scene(1024, 1024, 2000, 2000, 60.0);
    if (name == "edge") return edge_scene();
    std::string known;
    for (auto& n : builtin_scene_names())
        known += (known.empty() ? "" : ", ") + n;
    throw BadInput("unknown built-in scene '" + name + "' (known: " + known + ")");
}

} // namespace aa
