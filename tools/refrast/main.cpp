// refrast: the software reference image of a scene file.
//
//   refrast --scene S.json --out R.exr [--mode exact|emulate|filtered] ...
//
// exact     exact area sampling (box filter); --edge-mask-out writes the edge class as a PNG.
// emulate   what a correct GL gives by point sampling: --pattern-file F.json (a list of [x, y]
//           or {"position": [x, y], "weight": w, "time": t}) or --samples-grid N (N x N cell
//           centres); --filter weights the samples by the filter (then renormalises).
// filtered  weighted area sampling with --filter box|tent|gaussian.
// Bad input: one line on stderr naming the flag or file, exit 2, no output written. A failed
// write (a full disk): exit 1, one line naming the file, no output left either.
#include "app/tool_main.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/json_text.h"
#include "core/memory.h"
#include "core/parallel.h"
#include "image/image.h"
#include "image/mask.h"
#include "patterns/filter.h"
#include "reference/reference.h"
#include "scene/scene.h"

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace {
using aa::BadInput;
using nlohmann::json;

struct Options {
    std::string scene, out, mode = "exact", pattern_file, filter, edge_mask_out;
    std::string fill_rule = "top-left", geometry = "jittered";
    int samples_grid = 0, threads = 0, pass_bits = 0;
    int subpixel_bits = aa::ref::EmulateOptions{}.subpixel_bits;
    int quadrature = aa::ref::FilteredOptions{}.quadrature_points;
    double time = 0;
    bool json = false;
};

aa::Filter parse_filter(const std::string& name) {
    try {
        return aa::filter_from_name(name);
    } catch (const BadInput& e) {
        throw BadInput(std::string("--filter: ") + e.what());
    }
}

double number(const json& v, const std::string& where) {
    if (!v.is_number()) throw BadInput(where + ": expected a number, got " + aa::json_text(v));
    const double d = v.get<double>();
    if (!std::isfinite(d)) throw BadInput(where + ": expected a finite number");
    return d;
}

glm::dvec2 position(const json& v, const std::string& where) {
    if (!v.is_array() || v.size() != 2)
        throw BadInput(where + ": expected [x, y], got " + aa::json_text(v).substr(0, 40));
    return {number(v[0], where + "[0]"), number(v[1], where + "[1]")};
}

std::vector<aa::ref::Sample> read_pattern_file(const std::string& path, double default_time) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw BadInput(path + ": cannot read pattern file");
    std::stringstream text;
    text << in.rdbuf();
    json j;
    try {
        // A pattern file is a list of small objects: refuse deep nesting while parsing, before
        // a hostile file can exhaust the stack when the document is destroyed or printed.
        j = json::parse(text.str(), [&](int depth, json::parse_event_t, json&) {
            if (depth > 8) throw BadInput(path + ": nesting deeper than 8 levels");
            return true;
        });
    } catch (const json::exception& e) { // syntax errors and number overflow (1e999) alike
        throw BadInput(path + ": malformed JSON: " + aa::one_line(e.what()));
    }
    if (!j.is_array() || j.empty()) throw BadInput(path + ": expected a non-empty list of samples");
    if (j.size() > 65536) throw BadInput(path + ": more than 65536 samples");
    std::vector<aa::ref::Sample> samples;
    for (std::size_t k = 0; k < j.size(); ++k) {
        const std::string where = path + ": [" + std::to_string(k) + "]";
        aa::ref::Sample s;
        s.time = default_time;
        if (j[k].is_array()) {
            s.position = position(j[k], where);
        } else if (j[k].is_object()) {
            for (const auto& [key, value] : j[k].items())
                if (key != "position" && key != "weight" && key != "time")
                    throw BadInput(where + ": unknown field '" + key + "'");
            if (!j[k].contains("position")) throw BadInput(where + ": missing field 'position'");
            s.position = position(j[k]["position"], where + ".position");
            if (j[k].contains("weight")) s.weight = number(j[k]["weight"], where + ".weight");
            if (j[k].contains("time")) {
                s.time = number(j[k]["time"], where + ".time");
                if (s.time < 0 || s.time > 1)
                    throw BadInput(where + ".time: expected a time in [0, 1]");
            }
        } else {
            throw BadInput(where + ": expected [x, y] or an object with 'position'");
        }
        if (std::abs(s.position.x) > 64 || std::abs(s.position.y) > 64)
            throw BadInput(where + ": position more than 64 pixels from the pixel");
        samples.push_back(s);
    }
    return samples;
}

std::vector<aa::ref::Sample> emulation_samples(const Options& o) {
    std::vector<aa::ref::Sample> samples;
    if (!o.pattern_file.empty()) {
        samples = read_pattern_file(o.pattern_file, o.time);
    } else {
        for (int a = 0; a < o.samples_grid; ++a)
            for (int b = 0; b < o.samples_grid; ++b)
                samples.push_back(
                    {{(b + 0.5) / o.samples_grid, (a + 0.5) / o.samples_grid}, 1.0, o.time});
    }
    if (!o.filter.empty()) {
        const aa::Filter f = parse_filter(o.filter);
        for (auto& s : samples)
            s.weight *= f.eval(s.position.x - 0.5, s.position.y - 0.5);
    }
    double sum = 0;
    for (const auto& s : samples)
        sum += s.weight;
    if (!(std::abs(sum) > 1e-300))
        throw BadInput((o.pattern_file.empty() ? std::string("--samples-grid") : o.pattern_file) +
                       ": the sample weights sum to zero");
    for (auto& s : samples)
        s.weight /= sum;
    return samples;
}

void validate(const Options& o) {
    if (o.mode != "exact" && o.mode != "emulate" && o.mode != "filtered")
        throw BadInput("--mode: expected exact, emulate or filtered, got '" + o.mode + "'");
    aa::format_for_path(o.out); // throws for an unknown extension
    if (o.threads < 0) throw BadInput("--threads: expected 0 (all cores) or more");
    if (!(o.time >= 0 && o.time <= 1)) throw BadInput("--time: expected a time in [0, 1]");
    const bool emulate = o.mode == "emulate";
    if (!emulate && (!o.pattern_file.empty() || o.samples_grid))
        throw BadInput(std::string(o.pattern_file.empty() ? "--samples-grid" : "--pattern-file") +
                       ": only used with --mode emulate");
    if (emulate && o.pattern_file.empty() == (o.samples_grid == 0))
        throw BadInput("--mode emulate: give exactly one of --pattern-file or --samples-grid");
    if (o.samples_grid < 0 || o.samples_grid > 32) throw BadInput("--samples-grid: expected 1..32");
    if (!o.filter.empty()) {
        parse_filter(o.filter);
        if (o.mode == "exact") throw BadInput("--filter: needs --mode filtered or emulate");
    }
    if (!o.edge_mask_out.empty()) {
        if (o.mode != "exact") throw BadInput("--edge-mask-out: only with --mode exact");
        if (aa::format_for_path(o.edge_mask_out) != aa::ImageFormat::Png)
            throw BadInput("--edge-mask-out: '" + o.edge_mask_out + "': masks are .png files");
    }
    if (o.fill_rule != "top-left" && o.fill_rule != "bottom-left" && o.fill_rule != "top-right" &&
        o.fill_rule != "bottom-right")
        throw BadInput("--fill-rule: expected top-left, bottom-left, top-right or bottom-right, "
                       "got '" +
                       o.fill_rule + "'");
    if (o.geometry != "jittered" && o.geometry != "fixed")
        throw BadInput("--geometry: expected jittered or fixed, got '" + o.geometry + "'");
    if (o.subpixel_bits < 0 || o.subpixel_bits > 16)
        throw BadInput("--subpixel-bits: expected 0..16");
    if (o.pass_bits < 0 || o.pass_bits > 16) throw BadInput("--pass-bits: expected 0..16");
    if (o.quadrature < 2 || o.quadrature > 64) throw BadInput("--quadrature: expected 2..64");
}

int run(const Options& o) {
    validate(o);
    aa::retain_freed_memory(); // the parsed JSON tree's memory then serves the render
    // Both outputs checked before any work, then written all or nothing.
    aa::OutputFiles files;
    files.add("--out", o.out);
    if (!o.edge_mask_out.empty()) files.add("--edge-mask-out", o.edge_mask_out);
    const aa::Scene scene = aa::load_scene(o.scene);
    const int threads = o.threads ? o.threads : aa::default_thread_count();

    nlohmann::ordered_json report; // keys in this order on the line
    report["tool"] = "refrast";
    report["mode"] = o.mode;
    report["ms"] = 0.0; // filled in below
    report["width"] = scene.width;
    report["height"] = scene.height;
    report["scene"] = scene.name;
    report["primitives"] = scene.primitives.size();
    report["threads"] = threads;
    aa::Image image;
    std::vector<std::uint8_t> mask;
    std::vector<aa::ref::Sample> samples;
    if (o.mode == "emulate") samples = emulation_samples(o); // may throw: before any work

    const auto start = std::chrono::steady_clock::now();
    if (o.mode == "exact") {
        aa::ref::ExactResult r = aa::ref::render_exact(scene, {threads, o.time, {0.0, 0.0}});
        image = std::move(r.image);
        mask = std::move(r.edge_mask);
        std::size_t edges = 0;
        for (auto m : mask)
            edges += m;
        report["edge_pixels"] = edges;
        report["slow_pixels"] = r.stats.slow_pixels;
        report["worked_pixels"] = r.stats.worked_pixels;
        report["worked_parts"] = r.stats.worked_parts;
    } else if (o.mode == "emulate") {
        aa::ref::EmulateOptions eo;
        eo.fill_rule = o.fill_rule == "top-left"      ? aa::ref::FillRule::TopLeft
                       : o.fill_rule == "bottom-left"  ? aa::ref::FillRule::BottomLeft
                       : o.fill_rule == "top-right"    ? aa::ref::FillRule::TopRight
                                                       : aa::ref::FillRule::BottomRight;
        eo.geometry =
            o.geometry == "jittered" ? aa::ref::Geometry::Jittered : aa::ref::Geometry::Fixed;
        eo.subpixel_bits = o.subpixel_bits;
        eo.pass_quantization_bits = o.pass_bits;
        eo.threads = threads;
        image = aa::ref::render_emulated(scene, samples, eo);
        report["samples"] = samples.size();
        report["geometry"] = o.geometry;
        report["fill_rule"] = o.fill_rule;
    } else {
        const aa::Filter filter = parse_filter(o.filter.empty() ? "box" : o.filter);
        image = aa::ref::render_filtered(scene, filter, {threads, o.time, o.quadrature});
        report["filter"] = filter.name();
    }
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

    const auto stage = [&](const std::string& path, const std::vector<unsigned char>& bytes) {
        files.stage(path, {reinterpret_cast<const char*>(bytes.data()), bytes.size()});
    };
    stage(o.out, aa::encode_image(o.out, image));
    if (!o.edge_mask_out.empty())
        stage(o.edge_mask_out, aa::encode_mask(o.edge_mask_out, mask, scene.width, scene.height));
    files.commit();
    report["ms"] = std::round(ms * 100) / 100;
    report["out"] = o.out;
    if (o.json) std::cout << aa::json_text(report) << "\n";
    return aa::kExitOk;
}

} // namespace

// The program's body, run once per process or once per request of a --batch worker.
static int run_program(int argc, char** argv) {
    Options o;
    CLI::App app{"The software reference image of a scene: exact area sampling, GL point-sampling "
                 "emulation, or filtered area sampling.",
                 "refrast"};
    app.add_option("--scene", o.scene, "scene file (JSON)")->required();
    app.add_option("--out", o.out, "output image, .exr (float) or .png (8-bit)")->required();
    app.add_option("--mode", o.mode, "exact | emulate | filtered (default exact)");
    app.add_option("--pattern-file", o.pattern_file,
                   "emulate: JSON list of [x, y] or {position, weight, time}");
    app.add_option("--samples-grid", o.samples_grid, "emulate: an N x N grid of cell centres");
    app.add_option("--filter", o.filter, "box | tent | gaussian (filtered; emulate: weights)");
    app.add_option("--edge-mask-out", o.edge_mask_out, "exact: write the edge class as a PNG");
    app.add_option("--threads", o.threads, "worker threads (0: all cores)");
    app.add_option("--time", o.time, "shutter time in [0, 1] (motion)");
    app.add_option("--fill-rule", o.fill_rule, "emulate: top-left | bottom-left | top-right | bottom-right");
    app.add_option("--geometry", o.geometry, "emulate: jittered (accumulation) | fixed (MSAA)");
    app.add_option("--subpixel-bits", o.subpixel_bits, "emulate: vertex snapping (0: none)");
    app.add_option("--pass-bits", o.pass_bits, "emulate: quantise each pass (8: RGBA8)");
    app.add_option("--quadrature", o.quadrature, "filtered: Gauss-Legendre points per slab");
    app.add_flag("--json", o.json, "print one line of JSON with the timing");
    return aa::tool_main(app, argc, argv, [&] { return run(o); });
}

int main(int argc, char** argv) {
    return aa::program_main(argc, argv, run_program);
}
