// render_exact: per pixel, the exact visible area of every primitive (coverage.h), composited.
#include "core/huge_pages.h"
#include "core/parallel.h"
#include "reference/coverage.h"
#include "reference/reference.h"

#include <atomic>
#include <cstdint>
#include <cstring>

namespace aa::ref {
namespace {

// Areas below this are rounding noise of the integration (double sums of O(1) terms over a
// few dozen slabs): a pixel is an edge only if some colour's area clearly lies inside (0, 1).
constexpr double kEdgeAreaTolerance = 1e-9;

bool is_edge(const WindowScene& scene, const detail::VisibleParts& parts) {
    auto colour = [&](int who) { return who < 0 ? scene.background : scene.primitives[who].color; };
    for (std::size_t k = 0; k < parts.who.size(); ++k) {
        double pooled = 0; // area of every part showing this colour
        for (std::size_t l = 0; l < parts.who.size(); ++l)
            if (colour(parts.who[l]) == colour(parts.who[k])) pooled += parts.values[l];
        if (pooled > kEdgeAreaTolerance && pooled < 1 - kEdgeAreaTolerance) return true;
    }
    return false;
}

// A width x height image every pixel of which the caller will write. Nothing is written here
// (Image::rgba's allocator): each row's thread touches its rows first, so the page faults of
// a fresh 16 MiB buffer (1024^2 RGBA floats) are taken in parallel, on huge pages.
Image image_to_overwrite(int width, int height) {
    Image image;
    image.width = width;
    image.height = height;
    image.rgba.resize(std::size_t(width) * height * 4);
    return image;
}

// Pixels [i0, i1) of an RGBA float row set to c.
void fill_span(float* row, int i0, int i1, glm::vec4 c) {
    const float v[4] = {c.r, c.g, c.b, c.a};
    for (float* p = row + 4 * std::size_t(i0); p != row + 4 * std::size_t(i1); p += 4)
        std::memcpy(p, v, sizeof v);
}

} // namespace

ExactResult render_exact(const WindowScene& scene, int threads) {
    ExactResult result;
    result.image = image_to_overwrite(scene.width, scene.height);
    // The mask is zero-filled here, serially, since its type is the plain vector every mask
    // user takes; on huge pages where it holds some (4096^2: 16 MiB in 6-9 ms, 37 ms on
    // 4 KiB pages).
    const std::size_t pixels = std::size_t(scene.width) * scene.height;
    result.edge_mask.reserve(pixels);
    advise_huge_pages(result.edge_mask.data(), pixels);
    result.edge_mask.resize(pixels);
    const detail::Coverage coverage(scene, 0, scene.width, 0, scene.height, threads);
    std::atomic<std::size_t> slow{0}, worked{0}, worked_parts{0};
    const glm::vec4 background(scene.background);

    parallel_for(
        scene.height,
        [&](int j) {
            thread_local detail::RowScratch rs;
            thread_local detail::PixelScratch ps;
            thread_local detail::VisibleParts parts;
            coverage.classify_row(j, rs);
            std::size_t row_slow = 0, row_worked = 0, row_parts = 0;
            float* const row = result.image.rgba.data() + result.image.index(0, j);
            for (int i = 0; i < scene.width;) {
                // A run of pixels that one primitive (or nothing) covers alone: a span fill.
                if (const int sole = coverage.sole_cover(i, rs); sole != coverage.kNeedsWork) {
                    int end = i + 1;
                    while (end < scene.width && coverage.sole_cover(end, rs) == sole)
                        ++end;
                    fill_span(row, i, end,
                              sole < 0 ? background : glm::vec4(scene.primitives[sole].color));
                    i = end;
                    continue;
                }
                coverage.visible(i, j, rs, nullptr, ps, parts);
                glm::dvec4 c(0.0);
                for (std::size_t k = 0; k < parts.who.size(); ++k) {
                    const int who = parts.who[k];
                    c += parts.values[k] *
                         (who < 0 ? scene.background : scene.primitives[who].color);
                }
                result.image.set(i, j, glm::vec4(c));
                result.edge_mask[std::size_t(j) * scene.width + i] = is_edge(scene, parts);
                row_slow += parts.slow;
                ++row_worked;
                row_parts += parts.who.size();
                ++i;
            }
            slow += row_slow;
            worked += row_worked;
            worked_parts += row_parts;
        },
        threads);
    result.stats.slow_pixels = slow;
    result.stats.worked_pixels = worked;
    result.stats.worked_parts = worked_parts;
    return result;
}

std::vector<double> pixel_areas(const WindowScene& scene, int i, int j) {
    const detail::Coverage coverage(scene, i, i + 1, j, j + 1);
    detail::RowScratch rs;
    detail::PixelScratch ps;
    detail::VisibleParts parts;
    coverage.classify_row(j, rs);
    coverage.visible(0, j, rs, nullptr, ps, parts);
    std::vector<double> areas(scene.primitives.size() + 1, 0.0);
    for (std::size_t k = 0; k < parts.who.size(); ++k)
        areas[parts.who[k] < 0 ? scene.primitives.size() : std::size_t(parts.who[k])] +=
            parts.values[k];
    return areas;
}

ExactResult render_exact(const Scene& scene, const ExactOptions& options) {
    return render_exact(to_window(scene, options.offset_px, options.time, options.threads),
                        options.threads);
}

} // namespace aa::ref
