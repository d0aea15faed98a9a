// What aa_regress reads besides images: the scene folder with its sidecars, the bounds file of
// the exact-reference check, and the per-driver skip and known-failure lists. Every reader is
// strict: an unknown field, a wrong type or a missing file is BadInput naming file and field.
#pragma once

#include "scene/scene.h"

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace aa::regress {

// Metric name -> bound. The metrics (every message names one):
//   interior_max_abs  exact check: largest channel error over pixels the exact reference
//                     covers fully (edge mask 0)
//   edge_rmse         exact check: RMS channel error over the edge pixels (edge mask 1)
//   baseline_max_abs  baseline check: largest channel error against a stored baseline
using Bounds = std::map<std::string, double>;
inline const std::vector<std::string> kMetrics = {"interior_max_abs", "edge_rmse",
                                                  "baseline_max_abs"};

// One run of a technique on a scene: `technique` is the program (a sample) or "reference".
struct Variant {
    std::string technique;
    std::string name;                  // "" for the technique's defaults
    std::vector<std::string> args;     // the sample's flags (--samples 16 ...)
    std::vector<std::string> backends; // empty: every backend chosen on the command line
    Bounds fail, warn;                 // the sidecar's tolerances (over the bounds file's)
};

struct SceneCase {
    std::string name;                    // file stem (printable(): see there)
    std::filesystem::path file, sidecar; // sidecar empty when there is none
    Scene scene;
    std::vector<Variant> variants;
    // Not empty: the scene is bad input (its file or sidecar is malformed, its name is not
    // UTF-8, a sidecar has no scene): one line naming the file and the problem. Such a scene
    // has no variants; the run reports it as its own ERROR row and runs the others.
    std::string error;
};

// The scenes of `dir` (every *.json but *.regress.json and regress.lists.json), sorted by
// name, each with the variants of its sidecar or, without one, every technique's defaults.
// A sidecar without its scene is a SceneCase named after it, with its error. Throws BadInput
// only for the folder itself (missing, unlistable, no scene at all).
std::vector<SceneCase> load_scene_folder(const std::filesystem::path& dir,
                                         const std::vector<std::string>& techniques);

// `text` with each byte that is not part of a valid UTF-8 sequence written as \xNN (valid
// UTF-8, non-ASCII letters included, is kept): what results.json, junit.xml and index.html may
// hold, since JSON and XML are UTF-8. A file name of raw Latin-1 bytes, say, becomes readable.
std::string printable(const std::string& text);
bool is_utf8(const std::string& text);

// The bounds file: per technique a list of {"when": {setting: value}, metric: bound, ...};
// the last entry whose "when" the run's settings match wins, metric by metric. edge_rmse may be
// {"a": A, "b": B}: A * B^log2(samples) (piglit's partial-pixel limit). "mask_dilation_px": N
// (in for_run's result as a number) widens the edge class by N pixels, for filters wider than
// a pixel, whose footprint reaches pixels beside an edge.
class BoundsFile {
  public:
    static BoundsFile load(const std::filesystem::path& path);
    // The bounds for a run: `settings` is the sample's --json "settings" plus "samples".
    Bounds for_run(const std::string& technique, const nlohmann::json& settings) const;
    // Where each bound of for_run comes from (the entries' "source" texts), for messages.
    std::string source(const std::string& technique, const nlohmann::json& settings,
                       const std::string& metric) const;
    std::string path;

  private:
    nlohmann::json j_;
};

// regress.lists.json of a scene folder: {"skip": [entry...], "known_failures": [entry...]},
// entry = {"test": GLOB, "renderer": GLOB, "backend": GLOB, "reason": TEXT} ("reason" needed).
struct ListEntry {
    std::string test = "*", renderer = "*", backend = "*", reason;
};
struct Lists {
    std::vector<ListEntry> skip, known_failures;
    // The entry that matches, or nullptr.
    static const ListEntry* find(const std::vector<ListEntry>& list, const std::string& test,
                                 const std::string& renderer, const std::string& backend);
};
Lists load_lists(const std::filesystem::path& dir);

// glob (fnmatch, '*' also matches '/') of text.
bool glob_match(const std::string& glob, const std::string& text);

} // namespace aa::regress
