// Reconstruction filters, separable, centred on the pixel centre, in pixel units.
// Shared by the jitter patterns (weights per pass) and the reference's filtered mode.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

namespace aa {

enum class FilterKind { Box, Tent, Gaussian };

struct Filter {
    FilterKind kind = FilterKind::Box;
    double radius = 0.5; // support is [-radius, radius]^2 around the pixel centre
    double sigma = 0.5;  // Gaussian only

    static Filter box() { return {FilterKind::Box, 0.5, 0.0}; }
    // Tent (triangle) of radius 1: overlaps each neighbour by half a pixel on each side.
    static Filter tent(double r = 1.0) { return {FilterKind::Tent, r, 0.0}; }
    // pbrt-v4's default Gaussian: radius 1.5, sigma 0.5, the value at the radius subtracted so
    // the filter reaches zero at its edge.
    static Filter gaussian(double r = 1.5, double s = 0.5) { return {FilterKind::Gaussian, r, s}; }

    // One axis of the separable filter, at offset d from the centre (unnormalised): the value
    // of FilterProfile (below), which code evaluating it many times keeps instead.
    double eval1(double d) const;
    double eval(double dx, double dy) const { return eval1(dx) * eval1(dy); }
    // eval1 as a GLSL function `float <function>(float d)`, this filter's constants written in
    // (FilterProfile::glsl): shaders that filter use the one definition of the filters.
    std::string glsl(const char* function) const;
    // A: how many neighbouring pixels on every side a filtered pixel reads, so that a target
    // rendered for filtering must hold A more (a supersampled window, a multisampled one): 0 for
    // the box (its support is the pixel's own), ceil(radius) otherwise.
    int apron_px() const { return kind == FilterKind::Box ? 0 : int(std::ceil(radius)); }

    std::string name() const {
        switch (kind) {
        case FilterKind::Box:
            return "box";
        case FilterKind::Tent:
            return "tent";
        case FilterKind::Gaussian:
            return "gaussian";
        }
        return "?";
    }
};

// One axis of a filter with its constants precomputed, for inner loops (the reference's
// filtered integration evaluates it per slab and pixel).
//   value(d)     the profile at offset d: Filter::eval1
//   integral(d)  its antiderivative from -radius, in closed form (erf for the Gaussian)
struct FilterProfile {
    FilterKind kind;
    double radius, inv_two_sigma2 = 0, floor_value = 0, erf_scale = 0, erf_k = 0, erf_low = 0;

    explicit FilterProfile(const Filter& f) : kind(f.kind), radius(f.radius) {
        if (kind == FilterKind::Gaussian) {
            inv_two_sigma2 = 1 / (2 * f.sigma * f.sigma);
            floor_value = std::exp(-radius * radius * inv_two_sigma2); // subtracted: 0 at radius
            erf_scale = f.sigma * std::sqrt(std::numbers::pi / 2);
            erf_k = 1 / (f.sigma * std::sqrt(2.0));
            erf_low = std::erf(-radius * erf_k);
        }
    }

    double value(double d) const {
        d = std::abs(d);
        if (d > radius) return 0.0;
        switch (kind) {
        case FilterKind::Box:
            return 1.0;
        case FilterKind::Tent:
            return radius - d;
        case FilterKind::Gaussian:
            return std::max(0.0, std::exp(-d * d * inv_two_sigma2) - floor_value);
        }
        return 0.0;
    }

    // value() in GLSL, the same expression per kind beside it here, in float arithmetic with
    // the constants rounded once to float (tests/test_gl_filter.cpp compares it with
    // Filter::eval1).
    std::string glsl(const char* function) const {
        auto f = [](double v) {
            char buf[40];
            std::snprintf(buf, sizeof buf, "%.9g", double(float(v)));
            std::string s = buf;
            return s.find_first_of(".e") == std::string::npos ? s + ".0" : s;
        };
        std::string body;
        switch (kind) {
        case FilterKind::Box:
            body = "1.0";
            break;
        case FilterKind::Tent:
            body = f(radius) + " - d";
            break;
        case FilterKind::Gaussian:
            body = "max(0.0, exp(-d * d * " + f(inv_two_sigma2) + ") - " + f(floor_value) + ")";
            break;
        }
        return "float " + std::string(function) + "(float d) {\n    d = abs(d);\n    if (d > " +
               f(radius) + ") return 0.0;\n    return " + body + ";\n}\n";
    }

    double integral(double d) const {
        const double r = radius;
        d = std::clamp(d, -r, r);
        switch (kind) {
        case FilterKind::Box:
            return d + r;
        case FilterKind::Tent:
            return d <= 0 ? 0.5 * (d + r) * (d + r) : 0.5 * r * r + r * d - 0.5 * d * d;
        case FilterKind::Gaussian: // integral of exp(-t^2 / 2 s^2) - floor over [-r, d]
            return erf_scale * (std::erf(d * erf_k) - erf_low) - floor_value * (d + r);
        }
        return 0.0;
    }
};

inline double Filter::eval1(double d) const {
    return FilterProfile(*this).value(d);
}

inline std::string Filter::glsl(const char* function) const {
    return FilterProfile(*this).glsl(function);
}

// Parses "box", "tent" or "gaussian"; throws BadInput otherwise (defined in patterns.cpp).
Filter filter_from_name(const std::string& name);

} // namespace aa
