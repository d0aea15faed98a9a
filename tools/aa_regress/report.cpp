#include "report.h"

#include "config.h"
#include "core/atomic_file.h"
#include "image/compare.h"

#include <filesystem>
#include <sstream>

namespace aa::regress {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Full scales of the amplified diffs: against the reference, a quarter of the range (the
// samples' --diff-out scale: one sample in four wrong is white); against a baseline, four
// 8-bit steps (one step, the baseline bound, is a quarter of the ramp: visible, not white).
constexpr double kReferenceDiffScale = 0.25;
constexpr double kBaselineDiffScale = 4.0 / 255.0;
// Against the float reference every 8-bit output differs by up to half a step (rounding): those
// stay black, as in the samples' --diff-out (kDiffNoiseFloor, app/sample_app.h).
constexpr double kReferenceNoiseFloor = 0.51 / 255.0;

// Text for XML/HTML (both UTF-8 here): markup escaped, control bytes blanked, bytes that are not
// UTF-8 written as \xNN (printable()) so that the file stays well formed.
std::string xml(const std::string& text) {
    const std::string s = printable(text);
    std::string o;
    for (char c : s) {
        switch (c) {
        case '<':
            o += "&lt;";
            break;
        case '>':
            o += "&gt;";
            break;
        case '&':
            o += "&amp;";
            break;
        case '"':
            o += "&quot;";
            break;
        default:
            o += (static_cast<unsigned char>(c) < 0x20 && c != '\n') ? ' ' : c;
        }
    }
    return o;
}

std::string folder_name(const std::string& id) {
    std::string s = id;
    for (char& c : s)
        if (c == '/') c = '~';
    return s;
}

std::string joined(const std::vector<std::string>& lines) {
    std::string s;
    for (const auto& l : lines)
        s += (s.empty() ? "" : "\n") + l;
    return s;
}

// The failed test's images; returns the names written.
std::vector<std::string> write_artefacts(const fs::path& dir, const Result& r) {
    std::vector<std::string> names;
    if (!r.image) return names;
    fs::create_directories(dir);
    auto put = [&](const std::string& name, const Image& img) {
        write_image(dir / name, img);
        names.push_back(name);
    };
    put("test.png", *r.image);
    put("reference.png", *r.reference);
    put("diff_reference.png",
        diff_heatmap(*r.image, *r.reference, kReferenceDiffScale, kReferenceNoiseFloor));
    if (r.closest) {
        put("baseline.png", r.closest->image);
        put("diff_baseline.png", diff_heatmap(*r.image, r.closest->image, kBaselineDiffScale));
    }
    return names;
}

std::string html_page(const std::vector<Test>& tests, const std::vector<Result>& results,
                      const Summary& s) {
    std::ostringstream h;
    h << "<!doctype html><html><head><meta charset=\"utf-8\"><title>aa_regress</title><style>\n"
         "body{font-family:sans-serif;background:#222;color:#ddd} figure{display:inline-block;"
         "margin:4px} img{image-rendering:pixelated;width:calc(var(--w)*2px)} "
         ".flicker{position:relative;display:inline-block} .flicker img+img{position:absolute;"
         "left:0;top:0;animation:fl 1s steps(1) infinite} @keyframes fl{50%{opacity:0}} "
         "pre{color:#f88;white-space:pre-wrap} figcaption{font-size:small}</style></head><body>\n"
         "<h1>aa_regress</h1><p>"
      << s.pass << " passed, " << s.warn << " with warnings, " << s.fail << " failed, " << s.skip
      << " skipped, " << s.xfail << " known failures, " << s.error
      << " bad input.</p><p>Views per failed test: side by side (test, closest baseline, "
         "exact reference); flicker (test and baseline, or reference, alternating each half "
         "second); amplified differences (black = equal; white = 4 8-bit steps from the "
         "baseline, 0.25 from the reference).</p>\n";
    // Bad input first: nothing was rendered for it, and it is what the user must fix.
    bool any_error = false;
    for (std::size_t i = 0; i < tests.size(); ++i) {
        if (results[i].status != "error") continue;
        if (!any_error) h << "<h2>Bad input (not run)</h2><ul>\n";
        any_error = true;
        h << "<li><b>" << xml(tests[i].id) << "</b>: <pre>" << xml(results[i].error)
          << "</pre></li>\n";
    }
    if (any_error) h << "</ul>\n";
    for (std::size_t i = 0; i < tests.size(); ++i) {
        const Result& r = results[i];
        if ((r.status != "fail" && r.status != "xpass") || !r.image) continue;
        const std::string d = "failed/" + folder_name(tests[i].id) + "/";
        const std::string other = r.closest ? "baseline.png" : "reference.png";
        h << "<section style=\"--w:" << r.image->width << "\"><h2>" << xml(tests[i].id)
          << "</h2><pre>" << xml(joined(r.failures)) << "</pre>\n";
        auto fig = [&](const std::string& file, const std::string& caption) {
            h << "<figure><img src=\"" << d << file << "\"><figcaption>" << caption
              << "</figcaption></figure>";
        };
        fig("test.png", "test");
        if (r.closest) fig("baseline.png", "baseline " + xml(r.closest->path.filename().string()));
        fig("reference.png", "exact reference");
        h << "<br><figure><div class=\"flicker\"><img src=\"" << d << "test.png\"><img src=\"" << d
          << other << "\"></div><figcaption>flicker: test / " << other << "</figcaption></figure>";
        fig("diff_reference.png", "amplified diff vs reference");
        if (r.closest) fig("diff_baseline.png", "amplified diff vs baseline");
        h << "</section>\n";
    }
    h << "</body></html>\n";
    return h.str();
}

} // namespace

Summary write_reports(const Options& opt, const std::vector<Test>& tests,
                      const std::vector<Result>& results,
                      const std::map<std::string, Probe>& probes) {
    Summary s;
    json j = {{"tool", "aa_regress"},
              {"scenes_dir", printable(opt.scenes_dir.string())},
              {"renderers", json::object()},
              {"tests", json::array()}};
    for (const auto& [b, p] : probes)
        j["renderers"][b] = {{"renderer", p.renderer},         {"gl_version", p.gl_version},
                             {"mesa_version", p.mesa_version}, {"cpu_vendor", p.cpu_vendor},
                             {"available", p.available},       {"why", p.why}};
    std::ostringstream cases;
    const fs::path failed_dir = opt.out_dir / "failed";
    fs::create_directories(opt.out_dir); // checked writable before rendering
    fs::remove_all(failed_dir);          // this run's failures only
    for (std::size_t i = 0; i < tests.size(); ++i) {
        const Test& t = tests[i];
        const Result& r = results[i];
        if (r.status == "pass") ++s.pass;
        if (r.status == "warn") ++s.warn;
        if (r.status == "fail" || r.status == "xpass") ++s.fail;
        if (r.status == "skip") ++s.skip;
        if (r.status == "xfail") ++s.xfail;
        if (r.status == "error") ++s.error;
        std::vector<std::string> files;
        if (r.status == "fail" || r.status == "xpass")
            files = write_artefacts(failed_dir / folder_name(t.id), r);
        j["tests"].push_back({{"id", t.id},
                              {"scene", t.scene->name},
                              {"technique", t.variant ? t.variant->technique : ""},
                              {"variant", t.variant ? t.variant->name : ""},
                              {"backend", t.backend},
                              {"status", r.status},
                              {"error", r.error},
                              {"failures", r.failures},
                              {"warnings", r.warnings},
                              {"skip_reason", r.skip_reason},
                              {"known_failure", r.known_failure_reason},
                              {"baseline", r.matched.empty() ? json() : json(r.matched)},
                              {"baselines", t.baselines.size()},
                              {"metrics", r.metrics},
                              {"bounds", r.bounds},
                              {"provenance", r.provenance},
                              {"update", r.update},
                              {"artefacts", files},
                              {"wall_s", r.wall_s}});
        // A bad scene's row is the scene itself: its id has no technique part.
        const std::string name =
            t.id.size() > t.scene->name.size() ? t.id.substr(t.scene->name.size() + 1) : "scene";
        cases << "  <testcase classname=\"aa_regress." << xml(t.scene->name) << "\" name=\""
              << xml(name) << "\" time=\"" << r.wall_s << "\">";
        if (r.status == "error")
            cases << "<error type=\"bad input\" message=\"" << xml(r.error) << "\">" << xml(r.error)
                  << "</error>";
        else if (r.status == "fail" || r.status == "xpass")
            cases << "<failure message=\"" << xml(r.failures.empty() ? "" : r.failures[0]) << "\">"
                  << xml(joined(r.failures)) << "</failure>";
        else if (r.status == "skip")
            cases << "<skipped message=\"" << xml(r.skip_reason) << "\"/>";
        else if (r.status == "xfail")
            cases << "<skipped message=\"known failure: " << xml(r.known_failure_reason) << "\"/>";
        if (!r.warnings.empty())
            cases << "<system-out>" << xml(joined(r.warnings)) << "</system-out>";
        cases << "</testcase>\n";
    }
    j["summary"] = {{"pass", s.pass},
                    {"warn", s.warn},
                    {"fail", s.fail},
                    {"skip", s.skip},
                    {"known_failures", s.xfail},
                    {"error", s.error}};
    // replace: a byte that is not UTF-8 (a driver string, say) becomes U+FFFD rather than an
    // exception that would leave no report at all; names are made printable() above.
    write_text_atomically(opt.out_dir / "results.json",
                          j.dump(1, ' ', false, json::error_handler_t::replace) + "\n");
    std::ostringstream x;
    x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites>\n <testsuite "
         "name=\"aa_regress\" "
         "tests=\""
      << tests.size() << "\" failures=\"" << s.fail << "\" errors=\"" << s.error << "\" skipped=\""
      << s.skip + s.xfail << "\">\n"
      << cases.str() << " </testsuite>\n</testsuites>\n";
    write_text_atomically(opt.out_dir / "junit.xml", x.str());
    write_text_atomically(opt.out_dir / "index.html", html_page(tests, results, s));
    return s;
}

} // namespace aa::regress
