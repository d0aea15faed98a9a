#include "reference/motion.h"

#include "core/errors.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace aa::ref {

ShutterWeights ShutterWeights::box() {
    return ShutterWeights(Kind::Box);
}
ShutterWeights ShutterWeights::accelerate() {
    return ShutterWeights(Kind::Accelerate);
}
ShutterWeights ShutterWeights::decelerate() {
    return ShutterWeights(Kind::Decelerate);
}

ShutterWeights ShutterWeights::steps(const std::vector<double>& weights, const std::string& what) {
    if (weights.empty()) throw BadInput(what + ": expected at least one weight");
    // The weights are a density over the shutter: each finite and >= 0, not all zero. A
    // negative step would make the blur subtract light; nothing in the book asks for that.
    double largest = 0;
    for (std::size_t k = 0; k < weights.size(); ++k) {
        const double w = weights[k];
        if (!std::isfinite(w)) throw BadInput(what + ": expected finite weights");
        if (w < 0)
            throw BadInput(what + ": weight " + std::to_string(k + 1) +
                           " is negative (the weights are a density over the shutter: each >= 0)");
        largest = std::max(largest, w);
    }
    if (!(largest > 0)) throw BadInput(what + ": every weight is zero (nothing to normalise)");
    // Scaled by the largest first, so that weights near DBL_MAX (1e308,1e308) sum without
    // overflow: the density only depends on their ratios.
    double sum = 0;
    for (double w : weights)
        sum += w / largest;
    ShutterWeights s(Kind::Steps);
    const double mean = sum / double(weights.size());
    for (double w : weights)
        s.steps_.push_back((w / largest) / mean);
    return s;
}

ShutterWeights ShutterWeights::parse(const std::string& text, const std::string& what) {
    if (text == "box") return box();
    if (text == "accelerate") return accelerate();
    if (text == "decelerate") return decelerate();
    if (!text.empty() && text.back() == ',') throw BadInput(what + ": the list ends in a comma");
    std::vector<double> weights;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ',')) {
        const char* begin = item.c_str();
        char* end = nullptr;
        errno = 0;
        const double w = std::strtod(begin, &end);
        if (item.empty() || end == begin || *end != '\0')
            throw BadInput(what +
                           ": expected box, accelerate, decelerate or a list of numbers "
                           "like 1,2,1, got '" +
                           one_line(text, 40) + "'");
        weights.push_back(w);
    }
    return steps(weights, what);
}

double ShutterWeights::integral(double a, double b) const {
    switch (kind_) {
    case Kind::Box:
        return b - a;
    case Kind::Accelerate: // antiderivative of 2 (1 - t): 2t - t^2
        return (2 * b - b * b) - (2 * a - a * a);
    case Kind::Decelerate:
        return b * b - a * a;
    case Kind::Steps: {
        const double n = double(steps_.size());
        double sum = 0;
        for (std::size_t k = 0; k < steps_.size(); ++k) {
            const double lo = std::max(a, double(k) / n), hi = std::min(b, double(k + 1) / n);
            if (hi > lo) sum += steps_[k] * (hi - lo);
        }
        return sum;
    }
    }
    return 0;
}

std::string ShutterWeights::name() const {
    switch (kind_) {
    case Kind::Box:
        return "box";
    case Kind::Accelerate:
        return "accelerate";
    case Kind::Decelerate:
        return "decelerate";
    case Kind::Steps:
        return "steps";
    }
    return "";
}

std::vector<Sample> shutter_samples(int n, const ShutterWeights& weights,
                                    std::span<const glm::dvec2> positions) {
    if (n < 1) throw BadInput("time samples: expected at least 1, got " + std::to_string(n));
    if (!positions.empty() && positions.size() != std::size_t(n))
        throw BadInput("time samples: " + std::to_string(positions.size()) + " positions for " +
                       std::to_string(n) + " samples");
    std::vector<Sample> out;
    for (int k = 0; k < n; ++k) {
        Sample s;
        s.time = (k + 0.5) / n;
        s.weight = weights.integral(double(k) / n, double(k + 1) / n);
        if (!positions.empty()) s.position = positions[std::size_t(k)];
        out.push_back(s);
    }
    return out;
}

Scene shutter_scene(const Scene& scene, double start, double length) {
    if (!std::isfinite(start) || !std::isfinite(length) || !(length > 0))
        throw BadInput("shutter: expected a finite start and a positive length");
    Scene out = scene;
    for (Primitive& p : out.primitives) {
        if (!p.moves()) continue;
        for (glm::dvec3& v : p.vertices)
            v = p.at_time(v, start);
        // R(theta (s + L u)) (v - c) + c + (s + L u) T = R(L u theta)(v' - c') + c' + L u T with
        // v' = at_time(v, s) and c' = c + s T: the same kind of motion, started at v'.
        p.motion_rotate.center += start * p.motion_translate;
        p.motion_rotate.degrees *= length;
        p.motion_translate *= length;
        if (!p.rotates()) p.motion_rotate = {};
    }
    return out;
}

ExactResult render_exact_over_shutter(const Scene& scene, const ShutterWeights& weights,
                                      const ShutterOptions& options) {
    if (options.slabs < 1)
        throw BadInput("shutter quadrature: expected at least 1 slab, got " +
                       std::to_string(options.slabs));
    if (!scene.has_motion()) return render_exact(scene, {options.threads, 0.0, options.offset_px});

    const std::size_t pixels = std::size_t(scene.width) * scene.height;
    std::vector<double> sum(pixels * 4, 0.0);
    ExactResult out;
    out.edge_mask.assign(pixels, 0);
    Image first;
    for (int m = 0; m < options.slabs; ++m) {
        const double t = (m + 0.5) / options.slabs;
        const double w = weights.integral(double(m) / options.slabs, double(m + 1) / options.slabs);
        ExactResult at = render_exact(scene, {options.threads, t, options.offset_px});
        for (std::size_t p = 0; p < pixels; ++p) {
            for (int c = 0; c < 4; ++c)
                sum[p * 4 + c] += w * double(at.image.rgba[p * 4 + c]);
            bool changed = false;
            if (m > 0)
                for (int c = 0; c < 4; ++c)
                    changed = changed || at.image.rgba[p * 4 + c] != first.rgba[p * 4 + c];
            out.edge_mask[p] |= at.edge_mask[p] | std::uint8_t(changed);
        }
        out.stats.slow_pixels += at.stats.slow_pixels;
        out.stats.worked_pixels += at.stats.worked_pixels;
        out.stats.worked_parts += at.stats.worked_parts;
        if (m == 0) first = std::move(at.image);
    }
    out.image = Image(scene.width, scene.height);
    for (std::size_t i = 0; i < sum.size(); ++i)
        out.image.rgba[i] = float(sum[i]);
    return out;
}

} // namespace aa::ref
