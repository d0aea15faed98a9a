// imgcompare TEST REF: compares a rendered image against the reference, idiff-style.
//
// A pixel FAILS when its largest channel error (over R, G, B, A) is > --fail; the comparison
// PASSES when failing pixels are <= --failpercent percent of all pixels and no channel error
// exceeds --hardfail. --warn / --warnpercent do the same for a WARNING line that keeps exit 0.
// Defaults are idiff's: --fail 1e-6 --warn 1e-6 --failpercent 0 --hardfail inf, i.e. only an
// exact match passes (an 8-bit step is 1/255 = 0.0039).
//
// Exit: 0 pass, 1 fail, 2 bad input (unreadable image, size mismatch, bad flag, unwritable
// output), 1 also when writing an output fails (a full disk). A FAIL writes --diff and
// --error-mask (they show the failure); bad input or a failed write leaves neither behind.
#include "app/tool_main.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/json_text.h"
#include "image/compare.h"

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>

namespace {

using aa::BadInput;

struct Options {
    std::string test_path, ref_path;
    std::string fail = "1e-6", warn = "1e-6", hardfail = "inf";
    double failpercent = 0, warnpercent = 0;
    std::string edge_mask, diff_path, error_mask_path;
    std::string diff_scale; // empty = the largest finite pixel error
    bool quantize = false, json = false;
};

// Thresholds are decimals or fractions, so 8-bit steps read as written in tests: "2/255".
// Only a finite number >= 0 is a threshold: "2/0" or "1e999" would silently pass every pair.
// `allow_inf` admits the word "inf" itself (the default of --hardfail: no limit).
double parse_threshold(const std::string& flag, const std::string& text, bool allow_inf) {
    if (allow_inf && text == "inf") return std::numeric_limits<double>::infinity();
    auto parse = [&](const std::string& s) -> double {
        std::size_t used = 0;
        double v = 0;
        try {
            v = std::stod(s, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used == 0 || used != s.size())
            throw BadInput(flag + ": '" + text + "' is not a number or fraction like 2/255");
        return v;
    };
    const std::size_t slash = text.find('/');
    double v = slash == std::string::npos
                   ? parse(text)
                   : parse(text.substr(0, slash)) / parse(text.substr(slash + 1));
    if (!std::isfinite(v) || v < 0)
        throw BadInput(flag + ": '" + text + "' must be a finite number >= 0" +
                       (allow_inf ? " (or inf)" : ""));
    return v;
}

void check_percent(const std::string& flag, double p) {
    if (!(p >= 0 && p <= 100))
        throw BadInput(flag + ": " + std::to_string(p) + " is not a percentage in [0, 100]");
}

std::string fmt(double v, int precision = 4) {
    if (std::isnan(v)) return "nan";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    std::ostringstream s;
    s.precision(precision);
    s << v;
    return s.str();
}

std::string percent(std::size_t part, std::size_t whole) {
    return fmt(whole ? 100.0 * double(part) / double(whole) : 0.0, 3) + "%";
}

// One line per class: sizes, averages, and the worst pixel in GL and in file coordinates.
std::string rgba_text(glm::vec4 c) {
    return fmt(c.r) + " " + fmt(c.g) + " " + fmt(c.b) + " " + fmt(c.a);
}

std::string summary_line(const char* name, const aa::ErrorStats& s, const aa::Image& test,
                         const aa::Image& ref, double fail) {
    const int height = test.height;
    std::ostringstream o;
    o.width(9);
    o << std::left << name << s.pixels << " px  rmse " << fmt(s.rmse) << "  psnr "
      << (s.psnr == aa::kPsnrIdentical ? std::string("identical") : fmt(s.psnr) + " dB")
      << "  mean " << fmt(s.mean_abs) << "  max " << fmt(s.max_abs);
    if (s.max_channel >= 0)
        o << " at (" << s.max_x << ", " << s.max_y << ") " << aa::channel_name(s.max_channel)
          << " [y up; file row " << height - 1 - s.max_y << "] test "
          << rgba_text(test.at(s.max_x, s.max_y)) << " vs ref "
          << rgba_text(ref.at(s.max_x, s.max_y));
    o << "  over " << fmt(fail) << ": " << s.over_fail << " (" << percent(s.over_fail, s.pixels)
      << ")";
    if (s.nonfinite) o << "  nan/inf: " << s.nonfinite;
    return o.str();
}

struct Verdict {
    bool pass = true, warning = false;
    std::string line;
};

Verdict decide(const aa::ErrorStats& all, double fail, double failpercent, double hardfail,
               double warn, double warnpercent) {
    Verdict v;
    const double allowed = failpercent / 100.0 * double(all.pixels);
    const std::string failing = std::to_string(all.over_fail) + " of " +
                                std::to_string(all.pixels) + " pixels (" +
                                percent(all.over_fail, all.pixels) + ") have an error > " +
                                fmt(fail) + " (allowed " + fmt(failpercent) + "%)";
    if (double(all.over_fail) > allowed) {
        v.pass = false;
        v.line = "FAIL: " + failing;
    } else if (all.max_abs > hardfail) {
        v.pass = false;
        v.line = "FAIL: max error " + fmt(all.max_abs) + " > --hardfail " + fmt(hardfail);
    } else if (double(all.over_warn) > warnpercent / 100.0 * double(all.pixels)) {
        v.warning = true;
        v.line = "WARNING: " + std::to_string(all.over_warn) + " pixels (" +
                 percent(all.over_warn, all.pixels) + ") have an error > " + fmt(warn) +
                 "; PASS: " + failing;
    } else {
        v.line = all.over_fail ? "PASS: " + failing : "PASS";
    }
    return v;
}

void stage(aa::OutputFiles& files, const std::string& path, const aa::Image& image) {
    const std::vector<unsigned char> bytes = aa::encode_image(path, image);
    files.stage(path, {reinterpret_cast<const char*>(bytes.data()), bytes.size()});
}

int run(const Options& opt) {
    const double fail = parse_threshold("--fail", opt.fail, false);
    const double warn = parse_threshold("--warn", opt.warn, false);
    const double hardfail = parse_threshold("--hardfail", opt.hardfail, true);
    check_percent("--failpercent", opt.failpercent);
    check_percent("--warnpercent", opt.warnpercent);
    std::optional<double> diff_scale;
    if (!opt.diff_scale.empty()) {
        diff_scale = parse_threshold("--diff-scale", opt.diff_scale, false);
        if (*diff_scale == 0) throw BadInput("--diff-scale: must be > 0");
    }
    // Output paths are checked before any work so a bad one fails fast and writes nothing; the
    // two files are then written all or nothing.
    aa::OutputFiles files;
    for (const auto& [flag, out] :
         {std::pair{"--diff", opt.diff_path}, std::pair{"--error-mask", opt.error_mask_path}}) {
        if (out.empty()) continue;
        aa::format_for_path(out);
        files.add(flag, out);
    }

    aa::Image test = aa::read_image(opt.test_path);
    aa::Image ref = aa::read_image(opt.ref_path);
    if (test.width != ref.width || test.height != ref.height)
        throw BadInput("image sizes differ: '" + opt.test_path + "' is " +
                       std::to_string(test.width) + "x" + std::to_string(test.height) + ", '" +
                       opt.ref_path + "' is " + std::to_string(ref.width) + "x" +
                       std::to_string(ref.height));
    if (opt.quantize) test = aa::quantized8(test), ref = aa::quantized8(ref);
    std::vector<std::uint8_t> mask;
    if (!opt.edge_mask.empty()) mask = aa::read_mask(opt.edge_mask, test.width, test.height);

    const aa::Comparison cmp = aa::compare_images(
        test, ref, opt.edge_mask.empty() ? nullptr : &mask, aa::CompareOptions{fail, warn});
    const Verdict verdict = decide(cmp.all, fail, opt.failpercent, hardfail, warn, opt.warnpercent);

    double scale = 0;
    if (!opt.diff_path.empty()) {
        scale = diff_scale.value_or(
            std::isfinite(cmp.all.max_abs) && cmp.all.max_abs > 0 ? cmp.all.max_abs : 1.0);
        stage(files, opt.diff_path, aa::diff_heatmap(test, ref, scale));
    }
    if (!opt.error_mask_path.empty())
        stage(files, opt.error_mask_path, aa::error_mask(test, ref, fail));
    files.commit();

    if (opt.json) {
        nlohmann::json j = aa::to_json(cmp);
        j["test"] = opt.test_path;
        j["reference"] = opt.ref_path;
        j["width"] = test.width;
        j["height"] = test.height;
        j["quantize"] = opt.quantize;
        auto number = [](double v) {
            return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
        };
        j["thresholds"] = {{"fail", number(fail)},
                           {"failpercent", opt.failpercent},
                           {"hardfail", number(hardfail)},
                           {"warn", number(warn)},
                           {"warnpercent", opt.warnpercent}};
        j["failing"] = cmp.all.over_fail;
        j["warnings"] = cmp.all.over_warn;
        j["diff"] = opt.diff_path.empty() ? nlohmann::json() : nlohmann::json(opt.diff_path);
        j["diff_scale"] = opt.diff_path.empty() ? nlohmann::json() : nlohmann::json(scale);
        j["warning"] = verdict.warning;
        j["result"] = verdict.pass ? "pass" : "fail";
        std::cout << aa::json_text(j) << "\n";
    } else {
        std::cout << "test      " << opt.test_path << " (" << test.width << "x" << test.height
                  << (opt.quantize ? ", both quantised to 8 bits" : "") << ")\n"
                  << "reference " << opt.ref_path << "\n"
                  << summary_line("all", cmp.all, test, ref, fail) << "\n";
        if (cmp.has_mask)
            std::cout << summary_line("edge", cmp.edge, test, ref, fail) << "\n"
                      << summary_line("interior", cmp.interior, test, ref, fail) << "\n";
        if (!opt.diff_path.empty())
            std::cout << "diff      " << opt.diff_path << " (white = error >= " << fmt(scale)
                      << ")\n";
        if (!opt.error_mask_path.empty())
            std::cout << "errormask " << opt.error_mask_path
                      << " (magenta = test darker, red = test lighter)\n";
        std::cout << verdict.line << "\n";
    }
    return verdict.pass ? aa::kExitOk : aa::kExitFailure;
}

} // namespace

// The program's body, run once per process or once per request of a --batch worker.
static int run_program(int argc, char** argv) {
    Options opt;
    CLI::App app{"Compares TEST against the reference REF pixel by pixel (idiff-like).\n"
                 "A pixel fails when any of its R,G,B,A channels differs by more than --fail;\n"
                 "the result passes when failing pixels are <= --failpercent % of all.\n"
                 "Coordinates are GL's (y up from the bottom row). Exit 0 pass, 1 fail, 2 bad "
                 "input.",
                 "imgcompare"};
    app.add_option("TEST", opt.test_path, "image under test (.png, .exr)")->required();
    app.add_option("REF", opt.ref_path, "reference image (.png, .exr)")->required();
    app.add_option("--fail", opt.fail, "pixel fails above this channel error (number or N/255)")
        ->capture_default_str();
    app.add_option("--failpercent", opt.failpercent, "percent of pixels allowed to fail")
        ->capture_default_str();
    app.add_option("--hardfail", opt.hardfail, "fail if any channel error exceeds this")
        ->capture_default_str();
    app.add_option("--warn", opt.warn, "pixel warns above this channel error")
        ->capture_default_str();
    app.add_option("--warnpercent", opt.warnpercent, "percent of pixels allowed to warn")
        ->capture_default_str();
    app.add_option("--edge-mask", opt.edge_mask,
                   "PNG, white = edge pixel: also report edge and interior separately");
    app.add_option("--diff", opt.diff_path, "write an error heatmap (.png/.exr)");
    app.add_option("--diff-scale", opt.diff_scale,
                   "error shown white in --diff (default: the largest error)");
    app.add_option("--error-mask", opt.error_mask_path,
                   "write a dEQP-style error mask: magenta test darker, red test lighter");
    app.add_flag("--quantize", opt.quantize,
                 "round both images to 8 bits first (compare what RGBA8 can hold)");
    app.add_flag("--json", opt.json, "print one JSON line instead of the summary");

    return aa::tool_main(app, argc, argv, [&] {
        // What a regression tool reading stdout sees when there is no verdict.
        const auto say_error = [&](const std::exception& e) {
            if (opt.json)
                std::cout << aa::json_text(nlohmann::json{{"result", "error"},
                                                          {"error", aa::one_line(e.what())}})
                          << "\n";
        };
        try {
            return run(opt);
        } catch (const BadInput& e) {
            say_error(e);
            throw;
        } catch (const aa::WriteFailed& e) {
            say_error(e);
            throw;
        }
    });
}

int main(int argc, char** argv) {
    return aa::program_main(argc, argv, run_program);
}
