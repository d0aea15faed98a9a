// render_filtered: weighted area sampling with a separable filter wider than a pixel.
//
// Output pixel (i, j) = integral of filter(x - centre) * colour(x) over the plane / integral of
// the filter. The filter's support is split along the pixel grid: unit pixel (i + dx, j + dy)
// contributes the integral, over each primitive's exactly computed visible part in it, of the
// filter of output pixel (i, j), for every offset (dx, dy) within the support. The engine is
// render_exact's slab sweep (coverage.cpp) with weighted cell integrals: inside a slab each cell
// lies between two boundary curves, so its integral is
//     integral over y of  g(y) * [G(x_right(y)) - G(x_left(y))] dy,
// with g the filter's y-profile and G the antiderivative of its x-profile (closed form: tent
// piecewise quadratic, Gaussian via erf). The remaining 1D integral is done by Gauss-Legendre
// (in the angle for arcs, which keeps the integrand smooth). Filter kinks (a tent's apex and
// ends, the support's edges) are added as cuts, so each integrand is smooth in its slab.
//
// Error bound (quadrature only; geometry is exact as in render_exact):
//  - tent over polygons: the integrand is a cubic polynomial, which n >= 2 Gauss points
//    integrate exactly (measured 3e-16 against 24 points).
//  - Gaussian over polygons, and any filter over discs (trigonometric integrands in the angle):
//    Gauss-Legendre converges geometrically. Measured against 24 points, per weighted integral
//    (a pixel sums 9 of them and divides by the filter's integral, 1 for the tent, 0.37 for the
//    Gaussian), on triangles and discs: n = 4: 2e-7 tent, 1e-6 Gaussian; n = 6: 2e-11, 7e-10;
//    n = 8 (the default): 7e-16, 3e-13. The tests check 8 against 16 and a half-plane against
//    its 1D convolution.
#include "core/parallel.h"
#include "reference/coverage.h"
#include "reference/reference.h"

#include <cmath>

namespace aa::ref {

double filter_integral1(const Filter& f, double d) {
    return FilterProfile(f).integral(d);
}

Image render_filtered(const Scene& scene, const Filter& filter, const FilteredOptions& options) {
    // The box of one pixel is area sampling: the very same computation as render_exact.
    if (filter.kind == FilterKind::Box && filter.radius == 0.5)
        return render_exact(scene, {options.threads, options.time, {0.0, 0.0}}).image;

    const int W = scene.width, H = scene.height;
    // Unit pixels i + d, d in [dmin, dmax], meet the support [i + 0.5 - r, i + 0.5 + r].
    const int dmin = int(std::floor(0.5 - filter.radius));
    const int dmax = int(std::ceil(0.5 + filter.radius)) - 1;
    std::vector<int> offsets;
    for (int d = dmin; d <= dmax; ++d)
        offsets.push_back(d);
    const detail::WeightSet weights(filter, offsets, offsets,
                                    std::max(2, options.quadrature_points));
    const int M = weights.count();
    const double norm = std::pow(
        filter_integral1(filter, filter.radius) - filter_integral1(filter, -filter.radius), 2);

    // The scene continues outside the window: integrate a margin of |d| pixels around it.
    const WindowScene window = to_window(scene, {0.0, 0.0}, options.time, options.threads);
    const int col0 = dmin, col1 = W + dmax, ucols = col1 - col0;
    const detail::Coverage coverage(window, col0, col1, dmin, H + dmax);

    Image image(W, H);
    constexpr int kChunkRows = 32; // output rows per pass: bounds the contribution buffer
    std::vector<glm::dvec4> contrib;
    for (int j0 = 0; j0 < H; j0 += kChunkRows) {
        const int j1 = std::min(H, j0 + kChunkRows);
        const int urow0 = j0 + dmin, urows = (j1 + dmax) - urow0;
        contrib.assign(std::size_t(urows) * ucols * M, glm::dvec4(0.0));
        parallel_for(
            urows,
            [&](int r) {
                thread_local detail::RowScratch rs;
                thread_local detail::PixelScratch ps;
                thread_local detail::VisibleParts parts;
                coverage.classify_row(urow0 + r, rs);
                for (int x = 0; x < ucols; ++x) {
                    coverage.visible(x, urow0 + r, rs, &weights, ps, parts);
                    glm::dvec4* dst = &contrib[(std::size_t(r) * ucols + x) * M];
                    for (std::size_t k = 0; k < parts.who.size(); ++k) {
                        const int who = parts.who[k];
                        const glm::dvec4 c =
                            who < 0 ? window.background : window.primitives[who].color;
                        for (int m = 0; m < M; ++m)
                            dst[m] += parts.values[k * M + m] * c;
                    }
                }
            },
            options.threads);
        parallel_for(
            j1 - j0,
            [&](int jr) {
                const int j = j0 + jr;
                for (int i = 0; i < W; ++i) {
                    glm::dvec4 sum(0.0);
                    for (std::size_t ix = 0; ix < offsets.size(); ++ix)
                        for (std::size_t iy = 0; iy < offsets.size(); ++iy) {
                            const int ux = i + offsets[ix] - col0;
                            const int uy = j + offsets[iy] - urow0;
                            sum += contrib[(std::size_t(uy) * ucols + ux) * M +
                                           weights.index(int(ix), int(iy))];
                        }
                    image.set(i, j, glm::vec4(sum / norm));
                }
            },
            options.threads);
    }
    return image;
}

} // namespace aa::ref
