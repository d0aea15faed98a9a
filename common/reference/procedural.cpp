#include "reference/procedural.h"

#include <cmath>
#include <numbers>

namespace aa::ref {

namespace {

double sinc(double a) {
    return std::abs(a) < 1e-8 ? 1.0 - a * a / 6.0 : std::sin(a) / a;
}

} // namespace

Grating Grating::stripes(double period_px, double angle_deg, double phase) {
    const double a = angle_deg * std::numbers::pi / 180.0;
    const double w = 2.0 * std::numbers::pi / period_px;
    return {{w * std::cos(a), w * std::sin(a)}, phase};
}

double Grating::value(glm::dvec2 p) const {
    return 0.5 + 0.5 * std::cos(glm::dot(k, p) + phase);
}

double Grating::pixel_average(int i, int j) const {
    const glm::dvec2 c{i + 0.5, j + 0.5};
    return 0.5 + 0.5 * std::cos(glm::dot(k, c) + phase) * sinc(k.x / 2) * sinc(k.y / 2);
}

Image render_grating(const Grating& g, int width, int height) {
    Image image(width, height);
    for (int j = 0; j < height; ++j)
        for (int i = 0; i < width; ++i) {
            const float v = float(g.pixel_average(i, j));
            image.set(i, j, {v, v, v, 1.0f});
        }
    return image;
}

Image render_grating_sampled(const Grating& g, int width, int height,
                             std::span<const glm::dvec2> positions, bool quantize) {
    Image image(width, height);
    for (int j = 0; j < height; ++j)
        for (int i = 0; i < width; ++i) {
            double sum = 0.0;
            for (const glm::dvec2& p : positions) {
                const double v = g.value(glm::dvec2(i, j) + p);
                sum += quantize ? double(quantize8(float(v))) : v;
            }
            const float v = float(sum / double(positions.size()));
            image.set(i, j, {v, v, v, 1.0f});
        }
    return image;
}

} // namespace aa::ref
