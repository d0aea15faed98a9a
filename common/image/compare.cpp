#include "image/compare.h"

#include "core/errors.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace aa {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string size_text(const Image& img) {
    return std::to_string(img.width) + "x" + std::to_string(img.height);
}

void check_well_formed(const Image& img, const char* role) {
    if (img.width < 0 || img.height < 0 ||
        img.rgba.size() != std::size_t(img.width) * img.height * 4)
        throw BadInput(std::string(role) + " image data does not match its size " + size_text(img));
}

void check_same_size(const Image& test, const Image& ref) {
    check_well_formed(test, "test");
    check_well_formed(ref, "reference");
    if (test.width != ref.width || test.height != ref.height)
        throw BadInput("image sizes differ: test is " + size_text(test) + ", reference is " +
                       size_text(ref));
}

// See compare.h: a special value only matches itself, never hides below a threshold.
double channel_error(float t, float r) {
    if (t == r) return 0.0;
    if (std::isnan(t) && std::isnan(r)) return 0.0;
    if (!std::isfinite(t) || !std::isfinite(r)) return kInf;
    return std::abs(double(t) - double(r));
}

struct PixelError {
    double max = 0;   // pixel error: largest channel error
    int channel = -1; // where it is; -1 when all channels agree
    double sum_abs = 0, sum_sq = 0;
};

PixelError pixel_error(const float* t, const float* r) {
    PixelError e;
    for (int c = 0; c < 4; ++c) {
        const double d = channel_error(t[c], r[c]);
        e.sum_abs += d;
        e.sum_sq += d * d;
        if (d > e.max) e.max = d, e.channel = c;
    }
    return e;
}

// Running sums for one class of pixels; finish() turns them into ErrorStats.
struct Accumulator {
    ErrorStats s;
    double sum_abs = 0, sum_sq = 0;

    void add(const PixelError& e, int x, int y, const CompareOptions& opt) {
        ++s.pixels;
        sum_abs += e.sum_abs;
        sum_sq += e.sum_sq;
        if (e.max > s.max_abs)
            s.max_abs = e.max, s.max_x = x, s.max_y = y, s.max_channel = e.channel;
        if (e.max > opt.fail) ++s.over_fail;
        if (e.max > opt.warn) ++s.over_warn;
        if (!(e.max <= 0)) ++s.differing; // NaN differs too
        if (std::isinf(e.max)) ++s.nonfinite;
    }
    ErrorStats finish() const {
        ErrorStats out = s;
        if (out.pixels == 0) return out;
        const double values = 4.0 * double(out.pixels);
        const double mse = sum_sq / values;
        out.rmse = std::sqrt(mse);
        out.mean_abs = sum_abs / values;
        out.psnr = mse > 0 ? -10.0 * std::log10(mse) : kPsnrIdentical;
        return out;
    }
};

double luminance(const float* p) {
    return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
}

glm::vec3 ramp(double t) {
    // Stops chosen so neighbouring error levels differ in hue as well as brightness.
    struct Stop {
        double t;
        glm::vec3 c;
    };
    static const std::array<Stop, 6> stops = {{{0.00, {0.00f, 0.00f, 0.00f}},
                                               {0.10, {0.05f, 0.05f, 0.45f}},
                                               {0.35, {0.45f, 0.10f, 0.75f}},
                                               {0.60, {0.90f, 0.15f, 0.35f}},
                                               {0.85, {1.00f, 0.85f, 0.10f}},
                                               {1.00, {1.00f, 1.00f, 1.00f}}}};
    t = std::clamp(t, 0.0, 1.0);
    for (std::size_t i = 1; i < stops.size(); ++i) {
        if (t <= stops[i].t) {
            const float f = float((t - stops[i - 1].t) / (stops[i].t - stops[i - 1].t));
            return stops[i - 1].c + f * (stops[i].c - stops[i - 1].c);
        }
    }
    return stops.back().c;
}

} // namespace

Comparison compare_images(const Image& test, const Image& ref,
                          const std::vector<std::uint8_t>* edge_mask,
                          const CompareOptions& options) {
    check_same_size(test, ref);
    const std::size_t n = std::size_t(test.width) * test.height;
    if (edge_mask && edge_mask->size() != n)
        throw BadInput("edge mask has " + std::to_string(edge_mask->size()) +
                       " entries, the images are " + size_text(test) + " = " + std::to_string(n) +
                       " pixels");
    Accumulator all, edge, interior;
    for (int y = 0; y < test.height; ++y) {
        for (int x = 0; x < test.width; ++x) {
            const std::size_t i = std::size_t(y) * test.width + x;
            const PixelError e = pixel_error(&test.rgba[i * 4], &ref.rgba[i * 4]);
            all.add(e, x, y, options);
            if (edge_mask) ((*edge_mask)[i] ? edge : interior).add(e, x, y, options);
        }
    }
    Comparison c;
    c.all = all.finish();
    c.has_mask = edge_mask != nullptr;
    if (edge_mask) c.edge = edge.finish(), c.interior = interior.finish();
    return c;
}

std::vector<double> pixel_errors(const Image& test, const Image& ref) {
    check_same_size(test, ref);
    std::vector<double> out(std::size_t(test.width) * test.height);
    for (std::size_t i = 0; i < out.size(); ++i)
        out[i] = pixel_error(&test.rgba[i * 4], &ref.rgba[i * 4]).max;
    return out;
}

std::size_t count_over(const Image& test, const Image& ref, double tol) {
    const std::vector<double> errors = pixel_errors(test, ref);
    return std::size_t(std::count_if(errors.begin(), errors.end(), [&](double e) {
        return !(e <= tol); // also counts a NaN tol as "over": nothing is within it
    }));
}

double fraction_within(const Image& test, const Image& ref, double tol) {
    const std::size_t n = std::size_t(test.width) * test.height;
    const std::size_t over = count_over(test, ref, tol);
    return n ? double(n - over) / double(n) : 1.0;
}

Image diff_heatmap(const Image& test, const Image& ref, double full_scale, double noise_floor) {
    if (!(full_scale > 0) || !std::isfinite(full_scale))
        throw BadInput("diff full scale must be a positive number, got " +
                       std::to_string(full_scale));
    const std::vector<double> errors = pixel_errors(test, ref);
    Image out(test.width, test.height, glm::vec4(0, 0, 0, 1));
    for (int y = 0; y < out.height; ++y) {
        for (int x = 0; x < out.width; ++x) {
            const double e = errors[std::size_t(y) * out.width + x];
            // A one-step error at full scale 1 would be 0.4% of the ramp and read as black;
            // lifting every nonzero error to the ramp's dark-blue start keeps it visible.
            // Errors at or below the noise floor (e.g. the 8-bit rounding of an output against
            // a float reference) stay black, so only real differences light up.
            const double t = e <= noise_floor ? 0.0 : 0.10 + 0.90 * std::min(e / full_scale, 1.0);
            out.set(x, y, glm::vec4(ramp(t), 1.0f));
        }
    }
    return out;
}

Image error_mask(const Image& test, const Image& ref, double tol) {
    const std::vector<double> errors = pixel_errors(test, ref);
    Image out(test.width, test.height, glm::vec4(0, 0, 0, 1));
    for (int y = 0; y < out.height; ++y) {
        for (int x = 0; x < out.width; ++x) {
            const std::size_t i = std::size_t(y) * out.width + x;
            const float* t = &test.rgba[i * 4];
            const float* r = &ref.rgba[i * 4];
            glm::vec4 c(0, 0, 0, 1);
            if (errors[i] <= tol) {
                const float l = float(std::clamp(luminance(r), 0.0, 1.0)) * 0.25f;
                c = {l, l, l, 1};
            } else {
                const double dl = luminance(t) - luminance(r);
                if (dl < 0)
                    c = {1, 0, 1, 1}; // test darker: missing coverage
                else if (dl > 0)
                    c = {1, 0, 0, 1}; // test lighter: unexpected coverage
                else
                    c = {1, 1, 0, 1}; // same luminance (or NaN): hue/alpha differ
            }
            out.set(x, y, c);
        }
    }
    return out;
}

const char* channel_name(int channel) {
    static const char* names[] = {"R", "G", "B", "A"};
    return channel >= 0 && channel < 4 ? names[channel] : "-";
}

nlohmann::json to_json(const ErrorStats& s) {
    auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
    return {{"pixels", s.pixels},
            {"rmse", number(s.rmse)},
            {"psnr", number(s.psnr)},
            {"max_abs", number(s.max_abs)},
            {"mean_abs", number(s.mean_abs)},
            {"max_at", {s.max_x, s.max_y}},
            {"max_channel", s.max_channel},
            {"differing", s.differing},
            {"nonfinite", s.nonfinite}};
}

nlohmann::json to_json(const Comparison& c) {
    return {{"all", to_json(c.all)},
            {"edge", to_json(c.edge)},
            {"interior", to_json(c.interior)},
            {"has_mask", c.has_mask}};
}

} // namespace aa
