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

std::vector<SceneCase> load_scene_folder(const fs::path& dir,
                                         const std::vector<std::string>& techniques) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        throw BadInput("scene folder '" + dir.string() + "' does not exist or is not a folder");
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir, ec))
        if (e.is_regular_file() && e.path().extension() == ".json" && !is_sidecar(e.path()) &&
            e.path().filename() != "regress.lists.json")
            files.push_back(e.path());
    if (ec) throw BadInput("scene folder '" + dir.string() + "' cannot be listed");
    std::sort(files.begin(), files.end());
    // A sidecar without its scene is a typo the user wants to hear about.
    for (const auto& e : fs::directory_iterator(dir, ec)) {
        if (!is_sidecar(e.path())) continue;
        const std::string n = e.path().filename().string();
        if (!fs::exists(dir / (n.substr(0, n.size() - 13) + ".json")))
            throw BadInput("sidecar '" + e.path().string() + "' has no scene file beside it");
    }
    std::vector<SceneCase> out;
    for (const fs::path& f : files) {
        SceneCase c{f.stem().string(), f, {}, load_scene(f), {}};
        const fs::path sidecar = dir / (c.name + ".regress.json");
        if (fs::exists(sidecar)) {
            c.sidecar = sidecar;
            c.variants = sidecar_variants(sidecar, techniques);
        } else {
            for (const std::string& t : techniques)
                if (t != "reference") c.variants.push_back({t, "", {}, {}, {}, {}});
        }
        out.push_back(std::move(c));
    }
    if (out.empty()) throw BadInput("scene folder '" + dir.string() + "' holds no scene (*.json)");
    return out;
}

BoundsFile BoundsFile::load(const fs::path& path) {
    BoundsFile b;
    b.path = path.string();
    b.j_ = read_json(path, "bounds file");
    only_fields(b.j_, {"comment", "techniques"}, b.path);
    for (const auto& [technique, entries] : b.j_.at("techniques").items()) {
        if (!entries.is_array()) throw BadInput(b.path + ": " + technique + ": expected a list");
        for (const json& e : entries) {
            for (const auto& [key, value] : e.items()) {
                if (key == "when" || key == "source" || key == "measured" || key == "comment")
                    continue;
                if (key == "mask_dilation_px") {
                    if (!value.is_number_integer() || value.get<int>() < 0 || value.get<int>() > 8)
                        throw BadInput(b.path + ": " + technique +
                                       ": mask_dilation_px: expected 0..8");
                    continue;
                }
                if (key == "edge_rmse" && value.is_object()) { // piglit's a * b^log2(samples)
                    only_fields(value, {"a", "b"}, b.path + ": " + technique + ".edge_rmse");
                    bounds(json{{key, value.value("a", -1.0)}}, b.path + ": " + technique);
                    bounds(json{{key, value.value("b", -1.0)}}, b.path + ": " + technique);
                    continue;
                }
                bounds(json{{key, value}}, b.path + ": " + technique);
            }
        }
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
