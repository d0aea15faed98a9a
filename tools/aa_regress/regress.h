// aa_regress's run: the tests of a scene folder (scene x technique variant x backend), each
// rendered through the technique's served program and checked against the exact reference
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
};

struct Test {
    std::string id;  // scene/technique[.variant]/backend
    std::string key; // scene/technique[.variant]
    const SceneCase* scene = nullptr;
    const Variant* variant = nullptr;
    std::string backend; // "any" for the reference technique (no GL)
    std::vector<Baseline> baselines;
    std::filesystem::path baseline_stem; // <folder>/<technique>[.<variant>].<backend>
};

struct Result {
    std::string status = "pass"; // pass warn fail skip xfail xpass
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
