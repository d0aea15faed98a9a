#include "config.h"

#include "core/errors.h"

#include <algorithm>
#include <cmath>
#include <fnmatch.h>
#include <fstream>
#include <set>
#include <sstream>

namespace aa::regress {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json read_json(const fs::path& path, const std::string& what) {
    std::ifstream in(path);
    if (!in) throw BadInput(what + " '" + path.string() + "' cannot be read");
    std::ostringstream s;
    s << in.rdbuf();
    try {
        return json::parse(s.str());
    } catch (const json::exception& e) {
        throw BadInput(what + " '" + path.string() + "' is not JSON: " + one_line(e.what()));
    }
}

void only_fields(const json& j, const std::set<std::string>& allowed, const std::string& where) {
    if (!j.is_object()) throw BadInput(where + ": expected an object");
    for (const auto& [key, value] : j.items())
        if (!allowed.count(key)) throw BadInput(where + ": unknown field '" + key + "'");
}

std::vector<std::string> strings(const json& j, const std::string& where) {
    if (!j.is_array()) throw BadInput(where + ": expected a list of strings");
    std::vector<std::string> out;
    for (const json& v : j) {
        if (!v.is_string()) throw BadInput(where + ": expected a list of strings");
        out.push_back(v.get<std::string>());
    }
    return out;
}

Bounds bounds(const json& j, const std::string& where) {
    if (!j.is_object()) throw BadInput(where + ": expected an object of metric: bound");
    Bounds b;
    for (const auto& [metric, value] : j.items()) {
        if (std::find(kMetrics.begin(), kMetrics.end(), metric) == kMetrics.end())
            throw BadInput(where + ": unknown metric '" + metric +
                           "' (interior_max_abs, edge_rmse, baseline_max_abs)");
        if (!value.is_number() || !std::isfinite(value.get<double>()) || value.get<double>() < 0)
            throw BadInput(where + "." + metric + ": expected a finite number >= 0");
        b[metric] = value.get<double>();
    }
    return b;
}

const std::set<std::string> kVariantFields = {"name",      "args", "backends",
                                              "tolerance", "warn", "comment"};

Variant variant_from(const std::string& technique, const json& v, const std::string& where,
                     const Bounds& fail, const Bounds& warn) {
    only_fields(v, kVariantFields, where);
    Variant out{technique, v.value("name", std::string()), {}, {}, fail, warn};
    if (v.contains("name") && (!v["name"].is_string() || v["name"].get<std::string>().find_first_of(
                                                             "/ *?[") != std::string::npos))
        throw BadInput(where + ".name: expected a name without '/', spaces or wildcards");
    if (v.contains("args")) out.args = strings(v["args"], where + ".args");
    if (v.contains("backends")) out.backends = strings(v["backends"], where + ".backends");
    if (v.contains("tolerance"))
        for (auto& [m, b] : bounds(v["tolerance"], where + ".tolerance"))
            out.fail[m] = b;
    if (v.contains("warn"))
        for (auto& [m, b] : bounds(v["warn"], where + ".warn"))
            out.warn[m] = b;
    return out;
}

std::vector<Variant> sidecar_variants(const fs::path& path,
                                      const std::vector<std::string>& techniques) {
    const json j = read_json(path, "sidecar");
    const std::string where = path.string();
    only_fields(j, {"techniques", "tolerance", "warn", "comment"}, where);
    const Bounds fail =
        j.contains("tolerance") ? bounds(j["tolerance"], where + ": tolerance") : Bounds{};
    const Bounds warn = j.contains("warn") ? bounds(j["warn"], where + ": warn") : Bounds{};
    std::vector<Variant> out;
    if (!j.contains("techniques")) {
        for (const std::string& t : techniques)
            if (t != "reference") out.push_back({t, "", {}, {}, fail, warn});
        return out;
    }
    if (!j["techniques"].is_object())
        throw BadInput(where + ": techniques: expected an object of technique: settings");
    for (const auto& [technique, list] : j["techniques"].items()) {
        const std::string w = where + ": techniques." + technique;
        if (std::find(techniques.begin(), techniques.end(), technique) == techniques.end())
            throw BadInput(w + ": unknown technique");
        const json entries = list.is_array() ? list : json::array({list});
        std::set<std::string> names;
        for (std::size_t i = 0; i < entries.size(); ++i) {
            Variant v =
                variant_from(technique, entries[i], w + "[" + std::to_string(i) + "]", fail, warn);
            if (!names.insert(v.name).second)
                throw BadInput(w + ": two entries named '" + v.name + "'");
            out.push_back(std::move(v));
        }
    }
    return out;
}

bool is_sidecar(const fs::path& p) {
    const std::string n = p.filename().string();
    return n.size() > 13 && n.ends_with(".regress.json");
}

} // namespace

bool glob_match(const std::string& glob, const std::string& text) {
    return fnmatch(glob.c_str(), text.c_str(), 0) == 0;
}

namespace {
// The length of the valid UTF-8 sequence at text[at] (RFC 3629: no overlong forms, no
// surrogates, at most U+10FFFF), or 0 when the byte there starts none.
std::size_t utf8_length(const std::string& text, std::size_t at) {
    const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(text[i]); };
    const unsigned char c = byte(at);
    if (c < 0x80) return 1;
    std::size_t n = c >= 0xc2 && c <= 0xdf   ? 2
                    : c >= 0xe0 && c <= 0xef ? 3
                    : c >= 0xf0 && c <= 0xf4 ? 4
                                             : 0;
    if (n == 0 || at + n > text.size()) return 0;
    // The second byte's range depends on the first (excludes overlong forms and surrogates).
    const unsigned char lo = c == 0xe0 ? 0xa0 : c == 0xf0 ? 0x90 : 0x80;
    const unsigned char hi = c == 0xed ? 0x9f : c == 0xf4 ? 0x8f : 0xbf;
    if (byte(at + 1) < lo || byte(at + 1) > hi) return 0;
    for (std::size_t i = 2; i < n; ++i)
        if (byte(at + i) < 0x80 || byte(at + i) > 0xbf) return 0;
    return n;
}
} // namespace

bool is_utf8(const std::string& text) {
    for (std::size_t at = 0; at < text.size();) {
        const std::size_t n = utf8_length(text, at);
        if (n == 0) return false;
        at += n;
    }
    return true;
}

std::string printable(const std::string& text) {
    static const char* hex = "0123456789abcdef";
    std::string out;
    for (std::size_t at = 0; at < text.size();) {
        const std::size_t n = utf8_length(text, at);
        if (n) {
            out.append(text, at, n);
            at += n;
        } else {
            const unsigned char c = static_cast<unsigned char>(text[at++]);
            out += "\\x";
            out += hex[c >> 4];
            out += hex[c & 15];
        }
    }
    return out;
}

namespace {

// One scene file with its sidecar; bad input of either becomes the case's error.
SceneCase load_case(const fs::path& dir, const fs::path& file,
                    const std::vector<std::string>& techniques) {
    SceneCase c{printable(file.stem().string()), file, {}, {}, {}, {}};
    // Tests are named by the stem in results.json and junit.xml, which are UTF-8: a name of
    // other bytes cannot be written there, nor typed back into --filter reliably.
    if (!is_utf8(file.filename().string())) {
        c.error = "scene file name '" + printable(file.string()) +
                  "' is not UTF-8 (tests are named by it in results.json and junit.xml): "
                  "rename the file";
        return c;
    }
    try {
        c.scene = load_scene(file);
        const fs::path sidecar = dir / (file.stem().string() + ".regress.json");
        if (fs::exists(sidecar)) {
            c.sidecar = sidecar;
            c.variants = sidecar_variants(sidecar, techniques);
        } else {
            for (const std::string& t : techniques)
                if (t != "reference") c.variants.push_back({t, "", {}, {}, {}, {}});
        }
    } catch (const BadInput& e) {
        c.error = one_line(e.what());
    } catch (const std::exception& e) { // a reader's own exception: still this scene's problem
        c.error = "scene '" + file.string() + "': " + one_line(e.what());
    }
    if (!c.error.empty()) c.variants.clear();
    return c;
}

} // namespace

std::vector<SceneCase> load_scene_folder(const fs::path& dir,
                                         const std::vector<std::string>& techniques) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        throw BadInput("scene folder '" + dir.string() + "' does not exist or is not a folder");
    std::vector<fs::path> files, orphans;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
        if (!e.is_regular_file()) continue;
        const fs::path& p = e.path();
        if (is_sidecar(p)) {
            // A sidecar without its scene is a typo the user wants to hear about.
            const std::string n = p.filename().string();
            if (!fs::exists(dir / (n.substr(0, n.size() - 13) + ".json"))) orphans.push_back(p);
        } else if (p.extension() == ".json" && p.filename() != "regress.lists.json") {
            files.push_back(p);
        }
    }
    if (ec) throw BadInput("scene folder '" + dir.string() + "' cannot be listed");
    std::vector<SceneCase> out;
    for (const fs::path& f : files)
        out.push_back(load_case(dir, f, techniques));
    for (const fs::path& p : orphans) {
        const std::string n = p.filename().string();
        out.push_back({printable(n.substr(0, n.size() - 13)), p, {}, {}, {}, {}});
        out.back().error = "sidecar '" + printable(p.string()) + "' has no scene file beside it (" +
                           printable(n.substr(0, n.size() - 13)) + ".json)";
    }
    if (out.empty()) throw BadInput("scene folder '" + dir.string() + "' holds no scene (*.json)");
    std::sort(out.begin(), out.end(),
              [](const SceneCase& a, const SceneCase& b) { return a.name < b.name; });
    return out;
}

namespace {

// One entry of the bounds file, checked field by field so that for_run and source can read it
// without further checks (a wrong shape there would be a raw library exception).
void check_bounds_entry(const json& e, const std::string& where) {
    if (!e.is_object())
        throw BadInput(where + ": expected an object ({\"when\": {...}, metric: bound, ...})");
    for (const auto& [key, value] : e.items()) {
        const std::string w = where + "." + key;
        if (key == "when") {
            if (!value.is_object()) throw BadInput(w + ": expected an object of setting: value");
        } else if (key == "source") {
            if (!value.is_object()) throw BadInput(w + ": expected an object of metric: text");
            for (const auto& [metric, text] : value.items()) {
                if (std::find(kMetrics.begin(), kMetrics.end(), metric) == kMetrics.end())
                    throw BadInput(w + ": unknown metric '" + metric + "'");
                if (!text.is_string()) throw BadInput(w + "." + metric + ": expected a text");
            }
        } else if (key == "comment") {
            if (!value.is_string()) throw BadInput(w + ": expected a text");
        } else if (key == "measured") {
            // A free-form record of measured values, never read.
        } else if (key == "mask_dilation_px") {
            if (!value.is_number_integer() || value.get<int>() < 0 || value.get<int>() > 8)
                throw BadInput(w + ": expected an integer 0..8");
        } else if (key == "edge_rmse" && value.is_object()) { // piglit's a * b^log2(samples)
            only_fields(value, {"a", "b"}, w);
            for (const char* k : {"a", "b"}) {
                if (!value.contains(k)) throw BadInput(w + ": needs '" + k + "' (a * b^log2(N))");
                const json& x = value[k];
                if (!x.is_number() || !std::isfinite(x.get<double>()) || x.get<double>() < 0)
                    throw BadInput(w + "." + k + ": expected a finite number >= 0");
            }
        } else {
            bounds(json{{key, value}}, where);
        }
    }
}

} // namespace

BoundsFile BoundsFile::load(const fs::path& path) {
    BoundsFile b;
    b.path = path.string();
    b.j_ = read_json(path, "bounds file");
    const std::string where = "bounds file '" + printable(b.path) + "'";
    only_fields(b.j_, {"comment", "techniques"}, where);
    if (!b.j_.contains("techniques"))
        throw BadInput(where + ": techniques: missing (an object of technique: [entry, ...])");
    if (!b.j_["techniques"].is_object())
        throw BadInput(where + ": techniques: expected an object of technique: [entry, ...]");
    for (const auto& [technique, entries] : b.j_["techniques"].items()) {
        const std::string w = where + ": techniques." + technique;
        if (!entries.is_array()) throw BadInput(w + ": expected a list of entries");
        for (std::size_t i = 0; i < entries.size(); ++i)
            check_bounds_entry(entries[i], w + "[" + std::to_string(i) + "]");
    }
    return b;
}

namespace {
bool matches(const json& when, const json& settings) {
    for (const auto& [k, v] : when.items())
        if (!settings.contains(k) || settings[k] != v) return false;
    return true;
}
} // namespace

Bounds BoundsFile::for_run(const std::string& technique, const json& settings) const {
    Bounds out;
    const json& t = j_.at("techniques");
    if (!t.contains(technique)) return out;
    for (const json& e : t[technique])
        if (matches(e.value("when", json::object()), settings))
            for (const auto& [key, value] : e.items()) {
                if (key == "edge_rmse" && value.is_object()) {
                    const double n = std::max(1.0, settings.value("samples", 1.0));
                    out[key] =
                        value["a"].get<double>() * std::pow(value["b"].get<double>(), std::log2(n));
                } else if (value.is_number() && key != "measured") {
                    out[key] = value.get<double>();
                }
            }
    return out;
}

std::string BoundsFile::source(const std::string& technique, const json& settings,
                               const std::string& metric) const {
    std::string src;
    const json& t = j_.at("techniques");
    if (!t.contains(technique)) return src;
    for (const json& e : t[technique])
        if (matches(e.value("when", json::object()), settings) && e.contains(metric))
            src = e.contains("source") && e["source"].contains(metric)
                      ? e["source"][metric].get<std::string>()
                      : std::string();
    return src;
}

const ListEntry* Lists::find(const std::vector<ListEntry>& list, const std::string& test,
                             const std::string& renderer, const std::string& backend) {
    for (const ListEntry& e : list)
        if (glob_match(e.test, test) && glob_match(e.renderer, renderer) &&
            glob_match(e.backend, backend))
            return &e;
    return nullptr;
}

Lists load_lists(const fs::path& dir) {
    Lists lists;
    const fs::path path = dir / "regress.lists.json";
    if (!fs::exists(path)) return lists;
    const json j = read_json(path, "list file");
    only_fields(j, {"skip", "known_failures", "comment"}, path.string());
    for (const char* key : {"skip", "known_failures"}) {
        if (!j.contains(key)) continue;
        if (!j[key].is_array()) throw BadInput(path.string() + ": " + key + ": expected a list");
        for (const json& e : j[key]) {
            const std::string w = path.string() + ": " + key;
            only_fields(e, {"test", "renderer", "backend", "reason"}, w);
            for (const auto& [k, v] : e.items())
                if (!v.is_string()) throw BadInput(w + "." + k + ": expected a string");
            if (!e.contains("reason") || e["reason"].get<std::string>().empty())
                throw BadInput(w + ": every entry needs a 'reason'");
            ListEntry le{e.value("test", "*"), e.value("renderer", "*"), e.value("backend", "*"),
                         e["reason"].get<std::string>()};
            (std::string(key) == "skip" ? lists.skip : lists.known_failures).push_back(le);
        }
    }
    return lists;
}

} // namespace aa::regress
