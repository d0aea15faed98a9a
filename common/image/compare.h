// Comparing a rendered image against the exact reference.
//
// What is measured (the same in every function here):
// - A CHANNEL ERROR is |test - ref| of one of R, G, B, A, computed in double. Specials: equal
//   values (also the same infinity) and NaN vs NaN give 0; any other pair with a NaN or an
//   infinity gives +inf, so a NaN can never hide below a threshold.
// - A PIXEL ERROR is the largest of its four channel errors (idiff's rule: a pixel fails when any
//   channel is off by more than the threshold).
// - rmse and mean_abs average over all channel values (4 per pixel), max_abs is the largest
//   channel error, psnr = 10 log10(1 / mse) with peak 1.0.
// Coordinates are GL's: x right, y UP from the bottom row (row 0 of aa::Image); a file viewer
// shows pixel (x, y) at file row height - 1 - y.
#pragma once

#include "image/image.h"
#include "image/mask.h"

#include <cstddef>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <vector>

namespace aa {

// PSNR reported for identical images (mse = 0, where the formula gives +inf). Finite so JSON
// can carry it. No real difference reaches it: the smallest nonzero float error (1.4e-45) over
// 2^32 pixels still gives only about 993 dB.
inline constexpr double kPsnrIdentical = 999.0;

// Pixel thresholds that compare_images counts against (idiff's -fail / -warn). 1e-6 is idiff's
// default: far below an 8-bit step (1/255 = 0.0039), so by default only exact matches pass.
struct CompareOptions {
    double fail = 1e-6; // a pixel FAILS when its pixel error is > fail
    double warn = 1e-6; // a pixel WARNS when its pixel error is > warn
};

// Statistics over one class of pixels (all, edge or interior).
struct ErrorStats {
    std::size_t pixels = 0;       // pixels in the class; an empty class reads like an identical one
    double rmse = 0;              // sqrt(mean squared channel error over 4 * pixels values)
    double psnr = kPsnrIdentical; // dB, peak 1.0; kPsnrIdentical when rmse == 0
    double max_abs = 0;           // largest channel error
    double mean_abs = 0;          // mean channel error over 4 * pixels values
    int max_x = -1, max_y = -1;   // pixel of max_abs (GL y-up); ties: lowest y, then lowest x
    int max_channel = -1;         // 0..3 = R,G,B,A; all three -1 when no channel differs
    std::size_t over_fail = 0;    // pixels whose pixel error > CompareOptions::fail
    std::size_t over_warn = 0;    // pixels whose pixel error > CompareOptions::warn
    std::size_t nonfinite = 0;    // pixels with a NaN/inf channel error (they are in over_* too)
    std::size_t differing = 0;    // pixels with any channel error at all (> 0, or NaN)

    double fraction_over_fail() const { return pixels ? double(over_fail) / double(pixels) : 0; }
};

// `edge` and `interior` are filled only when compare_images gets a mask; otherwise their
// pixels are 0. all = edge + interior whenever a mask is given.
struct Comparison {
    ErrorStats all, edge, interior;
    bool has_mask = false;
};

// Compares test against ref. edge_mask, if given, has one entry per pixel (image/mask.h):
// nonzero = edge. Throws BadInput when the sizes differ (naming both) or the mask has the wrong
// number of entries.
Comparison compare_images(const Image& test, const Image& ref,
                          const std::vector<std::uint8_t>* edge_mask = nullptr,
                          const CompareOptions& options = {});

// The pixel error (see top) of every pixel, index y * width + x. Throws BadInput on size mismatch.
std::vector<double> pixel_errors(const Image& test, const Image& ref);

// Fraction of pixels whose pixel error is <= tol (1 for two empty images), and the number whose
// pixel error is > tol. Tests use them for "<= 2/255 on >= 99% of pixels". Note that k 8-bit
// steps (k / 255.0f) are a hair above k / 255.0 in double: allow k steps with (k + 0.5) / 255.
double fraction_within(const Image& test, const Image& ref, double tol);
std::size_t count_over(const Image& test, const Image& ref, double tol);

// A picture of the pixel error: black where equal; any nonzero error is at least dark blue, then
// the ramp runs through purple and red to yellow and white at full_scale (and above, and for
// NaN/inf). Errors <= noise_floor stay black. Opaque. Throws BadInput unless full_scale is
// finite and > 0.
Image diff_heatmap(const Image& test, const Image& ref, double full_scale,
                   double noise_floor = 0.0);

// dEQP-style error mask. Pixels with pixel error <= tol show the reference's luminance dimmed to
// a quarter (context). Failing pixels are MAGENTA when the test is darker than the reference
// (missing coverage for a light shape on a dark background), RED when it is lighter (unexpected
// coverage), YELLOW when the luminance agrees but a channel differs (hue or alpha). For a dark
// shape on a light background magenta and red swap meanings. Opaque.
Image error_mask(const Image& test, const Image& ref, double tol);

// JSON with stable keys: {"pixels","rmse","psnr","max_abs","mean_abs","max_at":[x,y],
// "max_channel","differing","nonfinite"}; a non-finite number is written as null. The counts
// against CompareOptions' thresholds are left out: only a caller that chose thresholds
// (imgcompare) knows what they mean, and reports them itself.
nlohmann::json to_json(const ErrorStats& stats);
// {"all":{...},"edge":{...},"interior":{...},"has_mask":bool}
nlohmann::json to_json(const Comparison& comparison);

// So that `nlohmann::json j = stats;` works too.
inline void to_json(nlohmann::json& j, const ErrorStats& s) {
    j = to_json(s);
}
inline void to_json(nlohmann::json& j, const Comparison& c) {
    j = to_json(c);
}

// "R", "G", "B", "A", or "-" for -1.
const char* channel_name(int channel);

} // namespace aa
