// flicker_study --out DIR [--pixels P] [--steps S] [--rows R] [--size F]
//
// The experiment of the book's Figure 10.2 (section 10.3, area sampling), measured with the
// reference: a bright square fragment F x F pixels (default 0.5 x 0.5, a quarter of a pixel)
// moves horizontally across the window in 1/S-pixel steps (default 1/8) over P pixels, in R
// rows that place it at R vertical offsets within a pixel row (default 8: 0, 1/8, ..., 7/8).
// Every position is rendered four ways:
//   aliased   point sampling at the pixel centre (what one GL pass gives, no snapping)
//   box       unweighted area sampling: the exact area in each pixel (render_exact)
//   tent      weighted area sampling, tent of radius 1 (render_filtered)
//   gaussian  weighted area sampling, Gaussian radius 1.5, sigma 0.5 (render_filtered)
// and the frame-to-frame flicker is measured (see kMeasures for what each number means).
//
// Writes DIR/flicker_study.csv (one row per method and vertical offset, plus "all"),
// DIR/flicker_study.json (the same with the definitions) and DIR/flicker_frames.csv (every
// frame: brightest pixel, total, apparent position), each atomically.
#include "app/tool_main.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "patterns/filter.h"
#include "reference/reference.h"
#include "scene/scene.h"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

// Free space around the fragment's path, in pixels: the widest filter (the Gaussian, radius
// 1.5) must stay inside the window, or the window's sum would miss part of the fragment.
constexpr int kMargin = 2;

struct Study {
    int pixels = 4;    // P: how far the fragment travels
    int steps = 8;     // S: positions per pixel (the book: 1/8-pixel steps)
    int rows = 8;      // R: vertical offsets
    double size = 0.5; // F: side of the square fragment in pixels (the book: 1/4 of a pixel)
    double brightness = 1.0;

    int width() const { return pixels + 2 * kMargin + 2; }
    int height() const { return 2 * kMargin + 2; }
    int frames() const { return pixels * steps + 1; } // both ends: the last step is measured too
    double x_at(int k) const { return kMargin + double(k) / steps; }
    double y_at(int row) const { return kMargin + double(row) / rows; }
    double energy() const { return brightness * size * size; } // the fragment's true total
};

// A window whose eye units are pixels, holding the fragment as two triangles.
aa::Scene fragment_scene(const Study& st, double x, double y) {
    aa::Scene s;
    s.name = "flicker";
    s.width = st.width();
    s.height = st.height();
    s.background = {0, 0, 0, 1};
    s.projection = {aa::Projection::Kind::Ortho, 0, double(s.width), 0, double(s.height), -1, 1};
    const glm::dvec4 white{st.brightness, st.brightness, st.brightness, 1};
    const double x1 = x + st.size, y1 = y + st.size;
    aa::Primitive a, b;
    a.vertices = {{x, y, 0}, {x1, y, 0}, {x1, y1, 0}};
    b.vertices = {{x, y, 0}, {x1, y1, 0}, {x, y1, 0}};
    a.color = b.color = white;
    s.primitives = {a, b};
    return s;
}

struct Method {
    std::string name;
    std::string what;
    std::function<aa::Image(const aa::Scene&)> render;
};

std::vector<Method> methods() {
    // The images are a few dozen pixels: one thread each is faster than spawning a pool.
    return {
        {"aliased", "point sampling at the pixel centre (one sample at (0.5, 0.5), no snapping)",
         [](const aa::Scene& s) {
             const aa::ref::Sample centre{{0.5, 0.5}, 1.0, 0.0};
             aa::ref::EmulateOptions o;
             o.subpixel_bits = 0; // the fragment's 1/8 steps are not to be moved by snapping
             o.threads = 1;
             return aa::ref::render_emulated(s, std::span(&centre, 1), o);
         }},
        {"box", "unweighted area sampling: exact covered area of each pixel",
         [](const aa::Scene& s) { return aa::ref::render_exact(s, {.threads = 1}).image; }},
        {"tent", "weighted area sampling: tent filter, radius 1 px",
         [](const aa::Scene& s) {
             return aa::ref::render_filtered(s, aa::Filter::tent(), {.threads = 1});
         }},
        {"gaussian", "weighted area sampling: Gaussian, radius 1.5 px, sigma 0.5 px",
         [](const aa::Scene& s) {
             return aa::ref::render_filtered(s, aa::Filter::gaussian(), {.threads = 1});
         }},
    };
}

// One rendered position, reduced to what the measures need.
struct Frame {
    int row = 0, step = 0;
    double x_offset = 0;                  // fragment's left edge, pixels from its start position
    double peak = 0;                      // the brightest pixel's value
    int peak_x = -1, peak_y = -1;         // where it is
    double total = 0;                     // sum over all pixels
    std::optional<double> centroid_error; // value-weighted centre x minus true centre x
    std::vector<double> pixels;           // red channel, row 0 = bottom
};

Frame measure_frame(const aa::Image& img, const Study& st, int row, int step) {
    Frame f;
    f.row = row;
    f.step = step;
    f.x_offset = double(step) / st.steps;
    double moment = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const double v = img.at(x, y).r;
            f.pixels.push_back(v);
            f.total += v;
            moment += v * (x + 0.5);
            if (v > f.peak) f.peak = v, f.peak_x = x, f.peak_y = y;
        }
    if (f.total > 0) f.centroid_error = moment / f.total - (st.x_at(step) + st.size / 2);
    return f;
}

// What one method did over a set of frames (one row, or all rows pooled).
struct Summary {
    int frames = 0;
    double peak_mean = 0, peak_min = 0, peak_max = 0;
    std::optional<double> peak_flicker;
    double max_pixel_step = 0;
    std::optional<double> max_step_relative;
    double total_mean = 0, total_min = 0, total_max = 0;
    std::optional<double> total_flicker;
    double visible_fraction = 0;
    std::optional<double> centroid_error_max;
};

// Relative range (max - min) / mean; empty when the mean is 0 (nothing was ever seen).
std::optional<double> relative_range(double lo, double hi, double mean) {
    if (!(mean > 0)) return std::nullopt;
    return (hi - lo) / mean;
}

// The frames of one row, steps in order. Means use whole periods only (steps 0 .. P*S-1; the
// last frame repeats the first one pixel on), so no phase is counted twice.
Summary summarise(const std::vector<const Frame*>& frames, const Study& st) {
    Summary s;
    s.peak_min = s.total_min = std::numeric_limits<double>::infinity();
    int periodic = 0, visible = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const Frame& f = *frames[i];
        s.peak_min = std::min(s.peak_min, f.peak);
        s.peak_max = std::max(s.peak_max, f.peak);
        s.total_min = std::min(s.total_min, f.total);
        s.total_max = std::max(s.total_max, f.total);
        if (f.step < st.pixels * st.steps) {
            ++periodic;
            s.peak_mean += f.peak;
            s.total_mean += f.total;
            if (f.total > 1e-12) ++visible;
        }
        if (f.centroid_error)
            s.centroid_error_max =
                std::max(s.centroid_error_max.value_or(0.0), std::abs(*f.centroid_error));
        // Consecutive positions of the same row: the change every pixel shows from one frame
        // to the next.
        if (i > 0 && frames[i - 1]->row == f.row && frames[i - 1]->step + 1 == f.step)
            for (std::size_t p = 0; p < f.pixels.size(); ++p)
                s.max_pixel_step =
                    std::max(s.max_pixel_step, std::abs(f.pixels[p] - frames[i - 1]->pixels[p]));
    }
    s.frames = int(frames.size());
    s.peak_mean /= periodic;
    s.total_mean /= periodic;
    s.visible_fraction = double(visible) / periodic;
    s.peak_flicker = relative_range(s.peak_min, s.peak_max, s.peak_mean);
    s.total_flicker = relative_range(s.total_min, s.total_max, s.total_mean);
    if (s.peak_mean > 0) s.max_step_relative = s.max_pixel_step / s.peak_mean;
    return s;
}

std::optional<double> max_of(std::optional<double> a, std::optional<double> b) {
    if (!a) return b;
    if (!b) return a;
    return std::max(*a, *b);
}

// All rows together. Flicker is what one moving fragment shows from frame to frame, so the
// flicker measures are the worst row's (comparing frames of different rows would count the
// rows' fixed vertical offsets as flicker); means, extremes and visibility pool every frame.
Summary combine(const std::vector<Summary>& rows, const Summary& pooled) {
    Summary s = pooled;
    s.peak_flicker = s.total_flicker = s.max_step_relative = std::nullopt;
    s.max_pixel_step = 0;
    for (const Summary& r : rows) {
        s.peak_flicker = max_of(s.peak_flicker, r.peak_flicker);
        s.total_flicker = max_of(s.total_flicker, r.total_flicker);
        s.max_step_relative = max_of(s.max_step_relative, r.max_step_relative);
        s.max_pixel_step = std::max(s.max_pixel_step, r.max_pixel_step);
    }
    return s;
}

// ---- Output ---------------------------------------------------------------------------------

const std::vector<std::pair<std::string, std::string>> kMeasures = {
    {"peak_mean", "mean over positions of the brightest pixel's value"},
    {"peak_min", "smallest value the brightest pixel takes over the positions"},
    {"peak_max", "largest value the brightest pixel takes over the positions"},
    {"peak_flicker",
     "(peak_max - peak_min) / peak_mean: how much the brightest pixel pulses as the fragment "
     "moves, relative to its average (0 = steady); empty when the fragment is never seen"},
    {"max_pixel_step",
     "largest change of any one pixel between two consecutive positions (1/S px apart), in "
     "the fragment's brightness units; the fragment's whole energy is brightness x area"},
    {"max_step_relative",
     "max_pixel_step / peak_mean: how abrupt the largest frame-to-frame change is compared "
     "with the level the brightest pixel usually has"},
    {"total_mean", "mean over positions of the sum of all pixels (the fragment's area x "
                   "brightness if the method conserves energy)"},
    {"total_flicker",
     "(total_max - total_min) / total_mean: how much the whole image brightens and dims as "
     "the fragment moves (0 = the fragment keeps its energy in every frame)"},
    {"visible_fraction", "share of positions in which any pixel is lit"},
    {"centroid_error_max",
     "largest |value-weighted centre x of the image - true centre x of the fragment| over "
     "the positions where it is seen, in pixels: how far the apparent position jumps"},
};

std::string num(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}
std::string num(const std::optional<double>& v) {
    return v ? num(*v) : "";
}
nlohmann::json js(const std::optional<double>& v) {
    return v ? nlohmann::json(*v) : nullptr;
}

nlohmann::json to_json(const Summary& s) {
    return {{"frames", s.frames},
            {"peak_mean", s.peak_mean},
            {"peak_min", s.peak_min},
            {"peak_max", s.peak_max},
            {"peak_flicker", js(s.peak_flicker)},
            {"max_pixel_step", s.max_pixel_step},
            {"max_step_relative", js(s.max_step_relative)},
            {"total_mean", s.total_mean},
            {"total_min", s.total_min},
            {"total_max", s.total_max},
            {"total_flicker", js(s.total_flicker)},
            {"visible_fraction", s.visible_fraction},
            {"centroid_error_max", js(s.centroid_error_max)}};
}

std::string csv_row(const std::string& method, const std::string& row, const std::string& y,
                    const Summary& s) {
    std::ostringstream o;
    o << method << ',' << row << ',' << y << ',' << s.frames << ',' << num(s.peak_mean) << ','
      << num(s.peak_min) << ',' << num(s.peak_max) << ',' << num(s.peak_flicker) << ','
      << num(s.max_pixel_step) << ',' << num(s.max_step_relative) << ',' << num(s.total_mean) << ','
      << num(s.total_min) << ',' << num(s.total_max) << ',' << num(s.total_flicker) << ','
      << num(s.visible_fraction) << ',' << num(s.centroid_error_max) << '\n';
    return o.str();
}

void write_outputs(const fs::path& dir, const Study& st, const std::vector<Method>& ms,
                   const std::vector<std::vector<Frame>>& frames) {
    std::ostringstream csv, frames_csv;
    csv << "method,row,y_offset,frames,peak_mean,peak_min,peak_max,peak_flicker,max_pixel_step,"
           "max_step_relative,total_mean,total_min,total_max,total_flicker,visible_fraction,"
           "centroid_error_max\n";
    frames_csv << "method,row,y_offset,step,x_offset,peak,peak_x,peak_y,total,centroid_error\n";
    nlohmann::json j;
    j["experiment"] = {
        {"book", "McReynolds & Blythe, Antialiasing, section 10.3, Figure 10.2"},
        {"fragment_size_px", st.size},
        {"brightness", st.brightness},
        {"fragment_energy", st.energy()},
        {"travel_px", st.pixels},
        {"step_px", 1.0 / st.steps},
        {"rows", st.rows},
        {"y_offsets_px",
         [&] {
             std::vector<double> v;
             for (int r = 0; r < st.rows; ++r)
                 v.push_back(double(r) / st.rows);
             return v;
         }()},
        {"window", {st.width(), st.height()}},
        {"note", "per row: means over whole pixel periods (steps 0..P*S-1), ranges and steps "
                 "over every frame. Row 'all' (summary): peak_flicker, max_pixel_step, "
                 "max_step_relative and total_flicker are the worst row's; the means, minima, "
                 "maxima and visible_fraction pool every frame of every row"}};
    for (const auto& m : ms)
        j["methods"][m.name] = m.what;
    for (const auto& [k, v] : kMeasures)
        j["measures"][k] = v;
    j["summary"] = nlohmann::json::object();
    j["rows"] = nlohmann::json::array();

    for (std::size_t mi = 0; mi < ms.size(); ++mi) {
        std::vector<const Frame*> all;
        std::vector<Summary> per_row;
        for (int r = 0; r < st.rows; ++r) {
            std::vector<const Frame*> row;
            for (const Frame& f : frames[mi])
                if (f.row == r) row.push_back(&f);
            all.insert(all.end(), row.begin(), row.end());
            const Summary s = summarise(row, st);
            per_row.push_back(s);
            const double y = double(r) / st.rows;
            csv << csv_row(ms[mi].name, std::to_string(r), num(y), s);
            nlohmann::json o = to_json(s);
            o["method"] = ms[mi].name;
            o["row"] = r;
            o["y_offset"] = y;
            j["rows"].push_back(o);
        }
        const Summary s = combine(per_row, summarise(all, st));
        csv << csv_row(ms[mi].name, "all", "", s);
        j["summary"][ms[mi].name] = to_json(s);
        for (const Frame& f : frames[mi])
            frames_csv << ms[mi].name << ',' << f.row << ',' << num(double(f.row) / st.rows) << ','
                       << f.step << ',' << num(f.x_offset) << ',' << num(f.peak) << ',' << f.peak_x
                       << ',' << f.peak_y << ',' << num(f.total) << ',' << num(f.centroid_error)
                       << '\n';
    }
    aa::write_text_atomically(dir / "flicker_study.csv", csv.str());
    aa::write_text_atomically(dir / "flicker_frames.csv", frames_csv.str());
    aa::write_text_atomically(dir / "flicker_study.json", j.dump(2) + "\n");
}

int run(int argc, char** argv) {
    CLI::App app{"Measures the flicker of a moving quarter-pixel fragment under point, box, "
                 "tent and Gaussian sampling (book 10.3, Figure 10.2).",
                 "flicker_study"};
    std::string out;
    Study st;
    app.add_option("--out", out, "output folder (created if missing)")->required();
    app.add_option("--pixels", st.pixels, "pixels the fragment travels")
        ->check(aa::IntegerIn(1, 64));
    app.add_option("--steps", st.steps, "positions per pixel (the book: 8)")
        ->check(aa::IntegerIn(1, 256));
    app.add_option("--rows", st.rows, "vertical offsets within a pixel")
        ->check(aa::IntegerIn(1, 64));
    app.add_option("--size", st.size, "side of the square fragment in pixels (0 < F <= 1)");
    aa::parse_cli(app, argc, argv);
    if (!(st.size > 0 && st.size <= 1)) // CLI::Range is closed; 0 would be an empty fragment
        throw aa::BadInput("--size " + num(st.size) + " is not in (0, 1]");

    const fs::path dir(out);
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (!fs::is_directory(dir)) throw aa::BadInput("--out '" + out + "' is not a folder");
    aa::check_writable(dir / "flicker_study.csv"); // fail fast, before the work

    const std::vector<Method> ms = methods();
    std::vector<std::vector<Frame>> frames(ms.size());
    for (int r = 0; r < st.rows; ++r)
        for (int k = 0; k < st.frames(); ++k) {
            const aa::Scene scene = fragment_scene(st, st.x_at(k), st.y_at(r));
            for (std::size_t mi = 0; mi < ms.size(); ++mi)
                frames[mi].push_back(measure_frame(ms[mi].render(scene), st, r, k));
        }
    write_outputs(dir, st, ms, frames);
    return aa::kExitOk;
}

} // namespace

// The program's body, run once per process or once per request of a --batch worker.
static int run_program(int argc, char** argv) {
    return aa::tool_main("flicker_study", argc, argv, run);
}

int main(int argc, char** argv) {
    return aa::program_main(argc, argv, run_program);
}
