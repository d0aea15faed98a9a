#include "regress.h"

#include "baseline.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/worker.h"
#include "faults.h"
#include "image/compare.h"
#include "reference/reference.h"
#include "report.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <regex>
#include <sstream>
#include <thread>
#include <unistd.h>

namespace aa::regress {

namespace fs = std::filesystem;
using nlohmann::json;
using worker::RunResult;

namespace {

// Defaults where neither the bounds file nor the sidecar names a bound for the baseline check.
// Same renderer, same CPU vendor: bit-identical outputs are expected; one 8-bit step (1/255,
// plus half a step for the float rounding of k/255) is allowed, as the old goldens allowed.
constexpr double kBaselineMaxAbsPng = 1.5 / 255.0;
// The reference is deterministic double arithmetic stored as float32 (~6e-8 relative): 1e-6
// leaves room only for the storage (the old reference_images/ideal check's bound).
constexpr double kBaselineMaxAbsExact = 1e-6;

std::string fmt(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4g", v);
    return buf;
}

std::string slug(const std::string& text) {
    std::string out;
    for (char c : text) {
        const char l = char(std::tolower(static_cast<unsigned char>(c)));
        if (std::isalnum(static_cast<unsigned char>(l)))
            out += l;
        else if (!out.empty() && out.back() != '-')
            out += '-';
    }
    while (!out.empty() && out.back() == '-')
        out.pop_back();
    return out.empty() ? "unknown" : out;
}

// The folder of one renderer's baselines: llvmpipe on Intel and on AMD CPUs may differ by one
// 8-bit step on edges, so the key is the renderer string and the CPU vendor.
std::string renderer_key(const Probe& p) {
    return slug(p.renderer) + "__" + (p.cpu_vendor.empty() ? "unknown-cpu" : p.cpu_vendor);
}

std::string last_line(const std::string& text) {
    std::string t = text;
    while (!t.empty() && (t.back() == '\n' || t.back() == '\r'))
        t.pop_back();
    const std::size_t nl = t.rfind('\n');
    return nl == std::string::npos ? t : t.substr(nl + 1);
}

// The technique program's own capability probe (`--caps --json`, the suite's aa_caps inside
// every sample), run as its own process: it reads no image, so it needs no worker (~0.2 s).
Probe probe_backend(const fs::path& program, const std::string& backend) {
    Probe p{backend, "", "", "", "", false, ""};
    const RunResult r =
        worker::Client(program.string()).run_alone({"--caps", "--json", "--backend", backend});
    if (r.rc != 0) {
        p.why = one_line(last_line(r.err));
        if (p.why.empty())
            p.why = program.filename().string() + " --caps --backend " + backend + " exited " +
                    std::to_string(r.rc);
        return p;
    }
    json j;
    try {
        j = json::parse(r.out);
    } catch (const json::exception& e) {
        p.why = program.filename().string() + " --caps --json --backend " + backend +
                " printed no JSON: " + one_line(e.what());
        return p;
    }
    if (!j.is_object()) {
        p.why = program.filename().string() + " --caps --json printed no JSON object";
        return p;
    }
    p.renderer = j.value("renderer", "");
    p.gl_version = j.value("version", "");
    p.cpu_vendor = j.value("cpu_vendor", "");
    std::smatch m;
    if (std::regex_search(p.gl_version, m, std::regex("Mesa ([0-9][0-9.]*)")))
        p.mesa_version = m[1];
    p.available = true;
    return p;
}

json provenance_of(const Probe& p, const Test& t) {
    json j = {{"renderer", p.renderer},         {"gl_version", p.gl_version},
              {"mesa_version", p.mesa_version}, {"backend", p.backend},
              {"cpu_vendor", p.cpu_vendor},     {"suite_version", AA_SUITE_VERSION},
              {"scene", t.scene->name},         {"technique", t.variant->technique},
              {"variant", t.variant->name},     {"args", t.variant->args}};
    return j;
}

std::string describe(const json& prov) {
    if (!prov.is_object()) return "no provenance recorded";
    auto s = [&](const char* k) { return prov.value(k, std::string("?")); };
    if (s("technique") == "reference") return "the exact reference, suite " + s("suite_version");
    return s("renderer") + ", Mesa " + s("mesa_version") + ", " + s("backend") + ", " +
           s("cpu_vendor") + ", suite " + s("suite_version");
}

// One baseline file, read and checked: a problem is its `error` (that test's failure, which the
// update modes repair by rewriting the file), never an exception that would stop the run.
Baseline load_baseline(const fs::path& p, const std::string& ext, const Scene& scene) {
    Baseline b{p, {}, json(), ""};
    const std::string name = "baseline '" + printable(p.string()) + "'";
    try {
        std::error_code ec;
        if (fs::is_regular_file(p, ec) && fs::file_size(p, ec) == 0 && !ec) {
            b.error = name + " is empty (0 bytes)";
            return b;
        }
        if (ext == ".png") {
            // The chunk walk first: it says what is wrong ("truncated", "CRC error") where the
            // codec only says that it failed.
            if (auto prov = read_png_provenance(p)) b.provenance = *prov;
            b.image = read_image(p);
        } else {
            b.image = read_image(p);
            const fs::path side = fs::path(p).replace_extension(".json");
            if (fs::exists(side)) {
                std::ifstream in(side);
                try {
                    b.provenance = json::parse(in);
                } catch (const json::exception&) {
                    b.error = "baseline provenance '" + printable(side.string()) + "' is not JSON";
                    return b;
                }
            }
        }
    } catch (const std::exception& e) {
        std::string why = one_line(e.what());
        b.error = why.find(p.filename().string()) == std::string::npos ? name + ": " + why : why;
        return b;
    }
    if (b.image.width != scene.width || b.image.height != scene.height)
        b.error = name + " is " + std::to_string(b.image.width) + "x" +
                  std::to_string(b.image.height) + " but the scene renders " +
                  std::to_string(scene.width) + "x" + std::to_string(scene.height);
    return b;
}

// The baselines of a test: <stem>_1.ext, <stem>_2.ext, ... up to the first gap. Each is read
// and checked now, before any rendering; one that cannot be used keeps its place (and number)
// with its error.
std::vector<Baseline> load_baselines(const fs::path& stem, const std::string& ext,
                                     const Scene& scene) {
    std::vector<Baseline> out;
    for (int k = 1;; ++k) {
        const fs::path p = stem.string() + "_" + std::to_string(k) + ext;
        std::error_code ec;
        if (!fs::exists(p, ec)) break;
        out.push_back(load_baseline(p, ext, scene));
    }
    return out;
}

// The exact reference of each scene, computed once (the edge mask of every check, and the
// image of the "reference" technique).
class ExactCache {
  public:
    const ref::ExactResult& get(const SceneCase& s, int threads) {
        std::unique_lock lock(m_);
        auto& slot = slots_[s.name];
        if (!slot) slot = std::make_shared<Slot>();
        auto keep = slot;
        lock.unlock();
        std::call_once(keep->once,
                       [&] { keep->result = ref::render_exact(s.scene, {.threads = threads}); });
        return keep->result;
    }

  private:
    struct Slot {
        std::once_flag once;
        ref::ExactResult result;
    };
    std::mutex m_;
    std::map<std::string, std::shared_ptr<Slot>> slots_;
};

struct Context {
    const Options& opt;
    const BoundsFile& bounds;
    const Lists& lists;
    const std::map<std::string, Probe>& probes;
    ExactCache exact;
    fs::path work;
    int ref_threads = 1;
};

// For filters wider than a pixel: a pixel is interior only when its filter footprint (radius
// <= n pixels) sees one colour, i.e. the exact image is the same over the (2n+1)^2 pixels around
// it, none of them an edge pixel, and the footprint stays inside the window (outside, the
// reference sees the scene and GL sees nothing). A pixel-aligned edge has no partially covered
// pixel, yet a tent or Gaussian blurs it: so the mask is grown from colour changes, not only
// from the edge class.
std::vector<std::uint8_t> widened(const ref::ExactResult& exact, int n) {
    if (n <= 0) return exact.edge_mask;
    const Image& img = exact.image;
    const int w = img.width, h = img.height;
    std::vector<std::uint8_t> out(exact.edge_mask.size(), 0);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            bool edge = x < n || y < n || x >= w - n || y >= h - n;
            for (int yy = std::max(0, y - n); !edge && yy <= std::min(h - 1, y + n); ++yy)
                for (int xx = std::max(0, x - n); !edge && xx <= std::min(w - 1, x + n); ++xx)
                    edge =
                        exact.edge_mask[std::size_t(yy) * w + xx] || img.at(xx, yy) != img.at(x, y);
            out[std::size_t(y) * w + x] = edge;
        }
    return out;
}

// Check (a): the image against the exact reference of the technique's filter.
void check_exact(Context& cx, const Test& t, const Image& image, const Image& reference,
                 const json& settings, Result& r) {
    const auto& exact = cx.exact.get(*t.scene, cx.ref_threads);
    Bounds fail = cx.bounds.for_run(t.variant->technique, settings);
    for (const auto& [m, b] : t.variant->fail)
        fail[m] = b;
    const int dilation = fail.count("mask_dilation_px") ? int(fail["mask_dilation_px"]) : 0;
    const std::vector<std::uint8_t> mask = widened(exact, dilation);
    const Comparison c = compare_images(image, reference, &mask);
    r.metrics["interior_max_abs"] = c.interior.max_abs;
    r.metrics["interior_max_at"] = {c.interior.max_x, c.interior.max_y};
    r.metrics["edge_rmse"] = c.edge.rmse;
    r.metrics["edge_pixels"] = c.edge.pixels;
    r.metrics["mask_dilation_px"] = dilation;
    const std::string bounds_name = fs::path(cx.bounds.path).filename().string();
    const std::string sidecar =
        t.scene->sidecar.empty() ? "" : t.scene->sidecar.filename().string();
    auto origin = [&](const std::string& metric) {
        if (t.variant->fail.count(metric)) return "bound from " + sidecar;
        const std::string src = cx.bounds.source(t.variant->technique, settings, metric);
        return "bound from " + bounds_name + (src.empty() ? "" : ": " + src);
    };
    const double values[2] = {c.interior.max_abs, c.edge.rmse};
    const char* names[2] = {"interior_max_abs", "edge_rmse"};
    bool any = false;
    for (int i = 0; i < 2; ++i) {
        if (!fail.count(names[i])) continue;
        any = true;
        r.bounds[names[i]] = fail[names[i]];
        std::string where;
        if (i == 0 && c.interior.max_channel >= 0)
            where = " at (" + std::to_string(c.interior.max_x) + ", " +
                    std::to_string(c.interior.max_y) + ") " + channel_name(c.interior.max_channel);
        if (!(values[i] <= fail[names[i]])) {
            r.exact_ok = false;
            r.failures.push_back(std::string("exact reference: ") + names[i] + " " +
                                 fmt(values[i]) + where + " > " + fmt(fail[names[i]]) + " (" +
                                 origin(names[i]) + ")");
        } else if (t.variant->warn.count(names[i]) && values[i] > t.variant->warn.at(names[i])) {
            r.warnings.push_back(std::string("exact reference: ") + names[i] + " " +
                                 fmt(values[i]) + " > warning tier " +
                                 fmt(t.variant->warn.at(names[i])) + " (bound " +
                                 fmt(fail[names[i]]) + ", " + sidecar + ")");
        }
    }
    // A technique with no bound is not judged by check (a) at all: that is a failure to fix
    // (its bounds, with their origin, in bounds.json or the sidecar), never a quiet pass.
    if (!any) {
        r.exact_ok = false;
        r.failures.push_back("exact reference: no bounds for technique '" + t.variant->technique +
                             "' in " + bounds_name +
                             (sidecar.empty() ? "" : " or " + sidecar) + ": cannot judge");
    }
}

// Check (b): the image against each accepted baseline; the first within bound is the match.
void check_baselines(const Test& t, const Image& image, double bound, std::optional<double> warn,
                     const std::string& bound_origin, Result& r) {
    r.had_baselines = !t.baselines.empty();
    r.bounds["baseline_max_abs"] = bound;
    r.metrics["baseline"] = nullptr;
    // A file that cannot be used fails the test even when another matches: left alone it
    // would stay broken unnoticed.
    for (const Baseline& b : t.baselines)
        if (!b.error.empty())
            r.failures.push_back("baseline: " + b.error +
                                 " (--update failed or --update force rewrites it)");
    double best = INFINITY;
    std::size_t usable = 0;
    for (const Baseline& b : t.baselines) {
        if (!b.error.empty()) continue;
        ++usable;
        const double d = compare_images(image, b.image).all.max_abs;
        if (d < best || !r.closest) best = d, r.closest = &b;
        if (d <= bound) {
            r.matched = b.path.filename().string();
            r.metrics["baseline_max_abs"] = d;
            r.metrics["baseline"] = r.matched;
            if (warn && d > *warn)
                r.warnings.push_back("baseline " + r.matched + ": baseline_max_abs " + fmt(d) +
                                     " > warning tier " + fmt(*warn) + " (bound " + fmt(bound) +
                                     ")");
            return;
        }
    }
    if (usable == 0) return;
    r.metrics["baseline_max_abs"] = best;
    r.failures.push_back("baseline: baseline_max_abs " + fmt(best) + " > " + fmt(bound) + " (" +
                         bound_origin + ") against all " + std::to_string(usable) +
                         " baseline(s); closest " + r.closest->path.filename().string() +
                         " rendered by " + describe(r.closest->provenance) +
                         "; this run: " + describe(r.provenance));
}

Result run_test(Context& cx, const Test& t,
                std::map<std::string, std::unique_ptr<worker::Client>>& workers, int index) {
    Result r;
    if (!t.variant) { // a bad scene's row
        r.status = "error", r.error = t.scene->error, r.exact_ok = false;
        return r;
    }
    const Variant& v = *t.variant;
    const bool is_reference = v.technique == "reference";
    const Probe* probe = is_reference ? nullptr : &cx.probes.at(t.backend);
    const std::string renderer = probe ? probe->renderer : "";
    if (const ListEntry* e = Lists::find(cx.lists.skip, t.id, renderer, t.backend)) {
        r.status = "skip", r.skip_reason = "listed in regress.lists.json: " + e->reason;
        return r;
    }
    if (probe && !probe->available) {
        r.status = "skip", r.skip_reason = probe->why;
        return r;
    }
    Image image, reference;
    json settings = json::object();
    if (is_reference) {
        const auto& exact = cx.exact.get(*t.scene, cx.ref_threads);
        image = reference = exact.image;
        r.provenance = {{"technique", "reference"},
                        {"suite_version", AA_SUITE_VERSION},
                        {"scene", t.scene->name}};
    } else {
        const fs::path dir = cx.work / std::to_string(index);
        fs::create_directories(dir);
        std::vector<std::string> args = {"--scene",
                                         fs::absolute(t.scene->file).string(),
                                         "--backend",
                                         t.backend,
                                         "--out",
                                         (dir / "out.png").string(),
                                         "--ref-out",
                                         (dir / "ref.exr").string(),
                                         "--json",
                                         "--repeat",
                                         "1",
                                         "--threads",
                                         std::to_string(cx.ref_threads)};
        if (cx.opt.fault == "missing-aa")
            args.insert(args.end(), {"--aliased-out", (dir / "aliased.png").string()});
        args.insert(args.end(), v.args.begin(), v.args.end());
        // The technique's worker (core/worker.h): one process per technique and thread runs
        // every test of it, a new one after a run that crashed it.
        auto& w = workers[v.technique];
        if (!w) w = std::make_unique<worker::Client>((cx.opt.bin_dir / v.technique).string());
        const RunResult run = w->run(args);
        r.wall_s = run.wall_s;
        if (run.rc == kExitUnavailable) {
            r.status = "skip", r.skip_reason = one_line(last_line(run.err));
            return r;
        }
        if (run.rc == kExitBadInput) {
            // The technique refused what it was given: the sidecar's args (or the scene, which
            // it may check more strictly than aa_regress): bad input of this test, not a
            // rendering failure.
            r.status = "error", r.exact_ok = false;
            const std::string said = one_line(last_line(run.err));
            if (!v.args.empty() && !t.scene->sidecar.empty()) {
                std::string args;
                for (const std::string& a : v.args)
                    args += (args.empty() ? "" : " ") + a;
                r.error = "sidecar '" + printable(t.scene->sidecar.string()) + "': techniques." +
                          v.technique + (v.name.empty() ? "" : " '" + v.name + "'") + " args [" +
                          args + "]: " + v.technique + " refused them (exit 2): " + said;
            } else {
                r.error = "scene '" + printable(t.scene->file.string()) + "': " + v.technique +
                          " refused it (exit 2): " + said;
            }
            return r;
        }
        if (run.rc != 0) {
            r.status = "fail";
            r.failures.push_back("render: " + v.technique + " exited " + std::to_string(run.rc) +
                                 ": " + one_line(last_line(run.err)));
            r.exact_ok = false;
            return r;
        }
        const json j = json::parse(last_line(run.out));
        settings = j.value("settings", json::object());
        settings["samples"] = j.value("samples", 0);
        r.metrics["frame_ms"] = j.value("frame_ms", 0.0);
        r.provenance = provenance_of(*probe, t);
        if (j.value("renderer", "") != probe->renderer)
            r.provenance["renderer"] = j.value("renderer", "");
        image = read_image(dir / "out.png");
        reference = read_image(dir / "ref.exr");
        if (!cx.opt.fault.empty()) {
            const Image aliased =
                cx.opt.fault == "missing-aa" ? read_image(dir / "aliased.png") : Image();
            const auto& bg = t.scene->scene.background;
            image = inject_fault(cx.opt.fault, image, aliased, glm::vec4(bg));
        }
        fs::remove_all(dir);
    }
    r.rendered = true;
    r.metrics["settings"] = settings;
    check_exact(cx, t, image, reference, settings, r);
    Bounds fail = cx.bounds.for_run(v.technique, settings);
    double bound = is_reference ? kBaselineMaxAbsExact : kBaselineMaxAbsPng;
    std::string origin = is_reference ? "default: float32 storage of the exact reference"
                                      : "default: one 8-bit step, same renderer";
    if (fail.count("baseline_max_abs"))
        bound = fail["baseline_max_abs"], origin = "bound from bounds file";
    if (v.fail.count("baseline_max_abs"))
        bound = v.fail.at("baseline_max_abs"),
        origin = "bound from " + t.scene->sidecar.filename().string();
    std::optional<double> warn;
    if (v.warn.count("baseline_max_abs")) warn = v.warn.at("baseline_max_abs");
    check_baselines(t, image, bound, warn, origin, r);
    r.image = std::move(image);
    r.reference = std::move(reference);
    r.status = !r.failures.empty() ? "fail" : !r.warnings.empty() ? "warn" : "pass";
    if (const ListEntry* e = Lists::find(cx.lists.known_failures, t.id, renderer, t.backend)) {
        r.known_failure_reason = e->reason;
        if (r.status == "fail") {
            r.status = "xfail";
        } else {
            r.status = "xpass";
            r.failures.push_back(
                "known failure passes: remove its entry from regress.lists.json (" + e->reason +
                ")");
        }
    }
    return r;
}

std::string line_for(const Test& t, const Result& r) {
    static const std::map<std::string, std::string> tag = {
        {"pass", "PASS "},  {"warn", "WARN "},  {"fail", "FAIL "}, {"skip", "SKIP "},
        {"xfail", "XFAIL"}, {"xpass", "XPASS"}, {"error", "ERROR"}};
    std::string line = tag.at(r.status) + " " + t.id;
    if (r.status == "skip") return line + ": " + r.skip_reason;
    if (r.status == "error") return line + ": bad input: " + r.error;
    if (!r.matched.empty())
        line += " (baseline " + r.matched + ")";
    else if (r.rendered && !r.had_baselines)
        line += " (no baseline yet)";
    for (const std::string& f : r.failures)
        line += "\n      " + f;
    for (const std::string& w : r.warnings)
        line += "\n      warning: " + w;
    if (r.status == "xfail") line += "\n      known failure: " + r.known_failure_reason;
    return line;
}

// Temporaries of an update that was killed (SIGKILL leaves no chance to clean up):
// ".<stem>.tmp.<pid>.<n><ext>" (core/atomic_file.cpp) of a process that no longer runs. They
// are never read as baselines (those are <stem>_<k><ext>); removed so they do not pile up.
void remove_stale_temporaries(const fs::path& folder) {
    static const std::regex temporary(R"(^\..*\.tmp\.([0-9]+)\.[0-9]+\.[a-z]+$)");
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) return;
    for (const auto& e : fs::directory_iterator(folder, ec)) {
        std::smatch m;
        const std::string name = e.path().filename().string();
        if (!std::regex_match(name, m, temporary)) continue;
        const pid_t pid = pid_t(std::stol(m[1]));
        if (pid != getpid() && kill(pid, 0) != 0 && errno == ESRCH) fs::remove(e.path(), ec);
    }
}

// Where the update step writes a test's image: over each baseline that cannot be used (in
// place, so the numbering keeps no gap and no broken file is left behind), else <stem>_1.
std::vector<fs::path> update_targets(const Test& t) {
    std::vector<fs::path> out;
    for (const Baseline& b : t.baselines)
        if (!b.error.empty()) out.push_back(b.path);
    if (out.empty()) {
        const bool is_reference = t.variant->technique == "reference";
        out.push_back(t.baseline_stem.string() + "_1" + (is_reference ? ".exr" : ".png"));
    }
    return out;
}

void write_baseline(const Context& cx, const Test& t, const Result& r, const fs::path& target) {
    fs::create_directories(target.parent_path());
    if (t.variant->technique == "reference") {
        write_image(target, *r.image);
        write_text_atomically(fs::path(target).replace_extension(".json"),
                              r.provenance.dump(1, ' ', false, json::error_handler_t::replace) +
                                  "\n");
    } else {
        write_png_baseline(target, *r.image, r.provenance, cx.work);
    }
}

// The update step, one test at a time in the tests' order. Returns the number of files
// written (or, with --dry-run, that would be).
int update_baselines(const Options& opt, const Context& cx, const std::vector<Test>& tests,
                     std::vector<Result>& results) {
    int changed = 0;
    for (std::size_t i = 0; i < tests.size(); ++i) {
        const Test& t = tests[i];
        Result& r = results[i];
        if (!r.rendered) continue;
        const bool unusable = std::any_of(t.baselines.begin(), t.baselines.end(),
                                          [](const Baseline& b) { return !b.error.empty(); });
        bool write = false;
        std::string why;
        if (opt.update == "force") {
            write = true;
        } else if (opt.update == "missing" && !r.had_baselines) {
            write = r.exact_ok;
            why = "fails the exact reference";
        } else if (opt.update == "failed" && r.had_baselines && (r.matched.empty() || unusable)) {
            write = r.exact_ok;
            why = "fails the exact reference";
        } else {
            continue;
        }
        if (!write) {
            r.update = "not updated: " + why + " (--update force writes it anyway)";
            std::cout << "      " << t.id << ": " << r.update << "\n";
            continue;
        }
        for (const fs::path& target : update_targets(t)) {
            ++changed;
            const std::string shown = printable(target.string());
            if (opt.dry_run) {
                r.update = "would write " + shown;
            } else {
                remove_stale_temporaries(target.parent_path());
                try {
                    write_baseline(cx, t, r, target);
                } catch (const std::exception& e) { // checked writable before; a disk full, say
                    --changed;
                    r.update = "not written: " + one_line(e.what());
                    r.failures.push_back("update: " + shown +
                                         " not written: " + one_line(e.what()));
                    r.status = "fail";
                    std::cout << "      " << t.id << ": " << r.update << "\n" << std::flush;
                    continue;
                }
                r.update = "wrote " + shown;
            }
            // Flushed: a caller watching the output knows which files are complete.
            std::cout << (opt.dry_run ? "DRY   " : "WROTE ") << shown << "\n" << std::flush;
        }
    }
    return changed;
}

// The ids of the tests that failed (or were bad input) in --out's results.json. Its shape is
// checked: a file that is not aa_regress's is bad input naming it, not a library exception.
std::vector<std::string> previous_failures(const fs::path& out_dir) {
    const fs::path path = out_dir / "results.json";
    const std::string where = "--rerun-failed: '" + printable(path.string()) + "'";
    std::ifstream in(path);
    if (!in) throw BadInput(where + ": no earlier results (run once without --rerun-failed)");
    json j;
    try {
        j = json::parse(in);
    } catch (const json::exception& e) {
        throw BadInput(where + " is not JSON: " + one_line(e.what()));
    }
    if (!j.is_object() || !j.contains("tests") || !j["tests"].is_array())
        throw BadInput(where + ": tests: expected a list of {\"id\", \"status\"} (an "
                               "aa_regress results.json)");
    std::vector<std::string> ids;
    for (std::size_t i = 0; i < j["tests"].size(); ++i) {
        const json& t = j["tests"][i];
        if (!t.is_object() || !t.contains("id") || !t["id"].is_string() || !t.contains("status") ||
            !t["status"].is_string())
            throw BadInput(where + ": tests[" + std::to_string(i) +
                           "]: expected an object with text fields id and status");
        const std::string status = t["status"].get<std::string>();
        if (status == "fail" || status == "xpass" || status == "error")
            ids.push_back(t["id"].get<std::string>());
    }
    return ids;
}

// One folder's path made comparable: absolute, links resolved as far as it exists, no "." or
// "..", no trailing separator.
fs::path comparable(const fs::path& p) {
    std::error_code ec;
    fs::path c = fs::weakly_canonical(fs::absolute(p), ec);
    if (ec) c = fs::absolute(p);
    c = c.lexically_normal();
    if (c.has_parent_path() && c.filename().empty()) c = c.parent_path();
    return c;
}

// Whether `inner` is `outer` or inside it.
bool within(const fs::path& inner, const fs::path& outer) {
    auto i = inner.begin();
    for (auto o = outer.begin(); o != outer.end(); ++o, ++i)
        if (i == inner.end() || *i != *o) return false;
    return true;
}

// --out apart from the scenes and the baselines. Equal to the scenes folder, results.json is
// read as a scene by the next run; inside either folder, the reports of every run travel with
// the scenes or the accepted images (a copy, a commit); containing either, each run's removal
// of failed/ and its reports share a tree with the inputs. All three are refused, so that the
// two kinds of folder never mix.
void check_out_apart(const Options& opt) {
    const fs::path out = comparable(opt.out_dir);
    const std::string o = "--out '" + printable(opt.out_dir.string()) + "'";
    const auto refuse = [&](const std::string& what, const fs::path& dir) {
        const fs::path d = comparable(dir);
        const std::string name = what + " '" + printable(dir.string()) + "'";
        const char* hint = ": give the reports a folder of their own";
        if (out == d) throw BadInput(o + " is the " + name + hint);
        if (within(out, d)) throw BadInput(o + " is inside the " + name + hint);
        if (within(d, out)) throw BadInput(o + " contains the " + name + hint);
    };
    refuse("scenes folder", opt.scenes_dir);
    refuse("baseline folder", opt.baselines_dir);
}

// That files can be made in `dir` (created with its parents when missing), tested before any
// rendering, creating nothing: the nearest part of it that exists must be a folder that takes
// a new entry (core/atomic_file.h's check_writable: an actual try, which root and /proc do not
// fool). `name` is the file the run will write there, for the message.
void check_folder_writable(const std::string& what, const fs::path& dir, const std::string& name) {
    const std::string given = what + " '" + printable(dir.string()) + "'";
    std::error_code ec;
    fs::path first_missing;
    fs::path at = fs::absolute(dir).lexically_normal();
    if (at.has_parent_path() && at.filename().empty()) at = at.parent_path();
    while (!fs::exists(at, ec)) {
        if (at == at.parent_path()) throw BadInput(given + ": no part of it exists");
        first_missing = at;
        at = at.parent_path();
    }
    if (!fs::is_directory(at, ec))
        throw BadInput(given + ": '" + printable(at.string()) + "' is not a folder");
    try {
        check_writable(first_missing.empty() ? at / name : first_missing);
    } catch (const BadInput& e) {
        throw BadInput(given + ": " + one_line(e.what()));
    }
}

} // namespace

int run(const Options& opt) {
    // --- Everything that can be bad input is read and checked before any work. ---
    std::vector<std::string> techniques;
    {
        std::stringstream s(AA_REGRESS_TECHNIQUES);
        for (std::string t; std::getline(s, t, ';');)
            techniques.push_back(t);
        techniques.push_back("reference");
    }
    for (const std::string& t : opt.techniques)
        if (std::find(techniques.begin(), techniques.end(), t) == techniques.end())
            throw BadInput("--technique: unknown technique '" + t + "'");
    check_out_apart(opt);
    const std::vector<SceneCase> scenes = load_scene_folder(opt.scenes_dir, techniques);
    const BoundsFile bounds = BoundsFile::load(opt.bounds_file);
    const Lists lists = load_lists(opt.scenes_dir);
    std::vector<std::string> rerun;
    if (opt.rerun_failed) rerun = previous_failures(opt.out_dir);
    // Where the run will write, tried now: found after rendering, a bad path would cost the
    // whole run's time and leave no report.
    check_folder_writable("--out", opt.out_dir, "results.json");
    const bool writes_baselines = !opt.update.empty() && !opt.dry_run;
    if (writes_baselines) check_folder_writable("--baselines", opt.baselines_dir, "baseline");

    // The tests, in a stable order: scenes by name, then the sidecar's order, then backends.
    // A bad scene is one row of its own, kept where --filter's scene part (before the first
    // '/') matches its name: its techniques are unknown, so nothing finer can be matched.
    const std::string filter_scene = opt.filter.substr(0, opt.filter.find('/'));
    const auto selected = [&](const std::string& id) {
        return !opt.rerun_failed || std::find(rerun.begin(), rerun.end(), id) != rerun.end();
    };
    std::vector<Test> tests;
    for (const SceneCase& s : scenes) {
        if (!s.error.empty() &&
            (glob_match(filter_scene, s.name) || glob_match(opt.filter, s.name)) &&
            selected(s.name))
            tests.push_back(Test{s.name, s.name, &s, nullptr, "", {}, {}});
        for (const Variant& v : s.variants) {
            if (!opt.techniques.empty() && std::find(opt.techniques.begin(), opt.techniques.end(),
                                                     v.technique) == opt.techniques.end())
                continue;
            const std::string key =
                s.name + "/" + v.technique + (v.name.empty() ? "" : "." + v.name);
            const std::vector<std::string> backends =
                v.technique == "reference" ? std::vector<std::string>{"any"} : opt.backends;
            for (const std::string& b : backends) {
                if (!v.backends.empty() && b != "any" &&
                    std::find(v.backends.begin(), v.backends.end(), b) == v.backends.end())
                    continue;
                Test t{key + "/" + b, key, &s, &v, b, {}, {}};
                if (!glob_match(opt.filter, t.key) && !glob_match(opt.filter, t.id) &&
                    !glob_match(opt.filter, s.name + "/" + v.technique))
                    continue;
                if (!selected(t.id)) continue;
                tests.push_back(std::move(t));
            }
        }
    }
    // Nothing to judge is a skip (77), said as one: a 0 would pass a CI job that tests nothing.
    if (tests.empty())
        throw Unavailable("no test of '" + printable(opt.scenes_dir.string()) +
                          "' matches the selection (--filter " + opt.filter +
                          ", --technique, --backend" +
                          (opt.rerun_failed ? ", --rerun-failed" : "") + ")");

    // What renders each backend: one probe per backend (its renderer names the baseline folder).
    std::map<std::string, Probe> probes;
    for (const Test& t : tests)
        if (t.variant && t.backend != "any" && !probes.count(t.backend))
            probes[t.backend] = probe_backend(opt.bin_dir / t.variant->technique, t.backend);
    for (Test& t : tests) {
        if (!t.variant) continue;
        const std::string tech = t.key.substr(t.scene->name.size() + 1);
        if (t.backend == "any") {
            t.baseline_stem = opt.baselines_dir / "reference" / t.scene->name;
            t.baselines = load_baselines(t.baseline_stem, ".exr", t.scene->scene);
        } else if (probes[t.backend].available) {
            t.baseline_stem = opt.baselines_dir / renderer_key(probes[t.backend]) / t.scene->name /
                              (tech + "." + t.backend);
            t.baselines = load_baselines(t.baseline_stem, ".png", t.scene->scene);
        }
        // Every folder an update may write, not only the top one (a read-only renderer
        // folder under a writable top, say).
        if (writes_baselines && !t.baseline_stem.empty())
            check_folder_writable("--baselines", t.baseline_stem.parent_path(), "baseline");
    }

    // --- Render and check, -j at a time; lines printed in the tests' order. ---
    const fs::path work = fs::temp_directory_path() / ("aa_regress." + std::to_string(getpid()));
    fs::create_directories(work);
    Context cx{opt,
               bounds,
               lists,
               probes,
               {},
               work,
               std::max(1, int(std::thread::hardware_concurrency()) / std::max(1, opt.jobs))};
    std::vector<Result> results(tests.size());
    std::vector<char> done(tests.size(), 0);
    std::atomic<std::size_t> next{0};
    std::mutex m;
    std::size_t printed = 0;
    auto worker = [&] {
        std::map<std::string, std::unique_ptr<worker::Client>> workers;
        for (std::size_t i; (i = next++) < tests.size();) {
            Result r;
            try {
                r = run_test(cx, tests[i], workers, int(i));
            } catch (const std::exception& e) {
                r.status = "fail";
                r.exact_ok = false;
                r.failures.push_back(std::string("error: ") + one_line(e.what()));
            }
            std::lock_guard lock(m);
            results[i] = std::move(r);
            done[i] = 1;
            while (printed < tests.size() && done[printed]) {
                std::cout << line_for(tests[printed], results[printed]) << "\n" << std::flush;
                ++printed;
            }
        }
    };
    std::vector<std::thread> pool;
    for (int k = 0; k < std::max(1, std::min<int>(opt.jobs, int(tests.size()))); ++k)
        pool.emplace_back(worker);
    for (auto& th : pool)
        th.join();

    int changed = 0;
    if (!opt.update.empty()) changed = update_baselines(opt, cx, tests, results);

    const Summary sum = write_reports(opt, tests, results, probes);
    fs::remove_all(work);
    std::cout << sum.pass << " passed, " << sum.warn << " with warnings, " << sum.fail
              << " failed, " << sum.skip << " skipped, " << sum.xfail << " known failures, "
              << sum.error << " bad input";
    if (!opt.update.empty())
        std::cout << "; " << changed << " baseline(s) " << (opt.dry_run ? "would be " : "")
                  << "written (--update " << opt.update << ")";
    std::cout << "\n";
    if (sum.fail || sum.error)
        std::cout << "failed images and page: " << printable((opt.out_dir / "index.html").string())
                  << "\n";
    std::cout << std::flush;
    // Bad input of a test is also said the suite's way, one line each on stderr naming the
    // file, so that a caller reading only stderr and the status hears of it.
    for (std::size_t i = 0; i < tests.size(); ++i)
        if (results[i].status == "error")
            std::fprintf(stderr, "aa_regress: bad input: %s\n", one_line(results[i].error).c_str());
    if (sum.fail) return kExitFailure;
    if (sum.error) return kExitBadInput;
    if (sum.pass + sum.warn + sum.xfail) return kExitOk;
    std::string why;
    for (const Result& r : results)
        if (r.status == "skip") {
            why = r.skip_reason;
            break;
        }
    std::fprintf(stderr, "SKIP: aa_regress: every test skipped (first: %s)\n",
                 one_line(why).c_str());
    return kExitUnavailable;
}

} // namespace aa::regress
