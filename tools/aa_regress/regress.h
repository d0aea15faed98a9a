// aa_regress's run: the tests of a scene folder (scene x technique variant x backend), each
// rendered by the technique's program (a --batch worker, core/worker.h) and checked against the exact reference
// and against the stored baselines of its renderer; then the update step and the reports.
#pragma once

#include "config.h"
#include "image/image.h"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace aa::regress {

struct Options {
    std::filesystem::path scenes_dir, baselines_dir, out_dir, bin_dir, bounds_file;
    std::vector<std::string> backends{"osmesa", "egl"};
    std::vector<std::string> techniques; // empty: every technique
    std::string filter = "*";
    int jobs = 1;
    std::string update; // "", failed, missing, force
    bool dry_run = false;
    bool rerun_failed = false;
    std::string fault; // test-only: --inject-fault KIND
};

// What rendered a backend's images (aa_caps --json), for provenance and messages.
struct Probe {
    std::string backend, renderer, gl_version, mesa_version, cpu_vendor;
    bool available = false;
    std::string why; // when not available
};

struct Baseline {
    std::filesystem::path path;
    Image image;
    nlohmann::json provenance; // null when the file has none
    // Not empty: the file cannot be used (unreadable, not a complete PNG/EXR, another size than
    // the scene): one line naming it. That is the test's failure; --update failed|force
    // rewrites the file in place.
    std::string error;
};

struct Test {
    std::string id;  // scene/technique[.variant]/backend; a bad scene's row: the scene's name
    std::string key; // scene/technique[.variant]
    const SceneCase* scene = nullptr;
    const Variant* variant = nullptr; // nullptr for a bad scene's row (scene->error)
    std::string backend;              // "any" for the reference technique (no GL)
    std::vector<Baseline> baselines;
    std::filesystem::path baseline_stem; // <folder>/<technique>[.<variant>].<backend>
};

struct Result {
    std::string status = "pass"; // pass warn fail skip xfail xpass error
    // status "error": the test's input is bad (its scene or sidecar, or the technique refused
    // the sidecar's args with exit 2): one line naming the file and the problem.
    std::string error;
    std::vector<std::string> failures, warnings;
    std::string skip_reason, known_failure_reason;
    std::string matched; // file name of the baseline that matched, "" for none
    bool rendered = false, exact_ok = true, had_baselines = false;
    nlohmann::json metrics = nlohmann::json::object();
    nlohmann::json bounds = nlohmann::json::object();
    nlohmann::json provenance; // of this run's image
    std::optional<Image> image, reference;
    const Baseline* closest = nullptr; // the baseline nearest to the image (for the artefacts)
    std::string update;                // what the update step did or would do
    double wall_s = 0;
};

int run(const Options& options);

} // namespace aa::regress
