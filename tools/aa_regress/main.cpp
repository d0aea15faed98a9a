// aa_regress SCENES_DIR: a visual regression test of a folder of scene files.
//
// Each scene x each technique (every sample of the suite is one; settings from the scene's
// sidecar <scene>.regress.json or the technique's defaults) x each backend is rendered and
// checked twice:
//   (a) against the exact reference: pixels inside shapes (edge mask 0) within
//       interior_max_abs, edge pixels by RMS within edge_rmse; bounds per technique from
//       tools/aa_regress/bounds.json, so a wrong driver fails with no baseline at all;
//   (b) against the accepted baselines of this renderer (<test>_1.png, _2.png, ...): the first
//       within baseline_max_abs is named as the match.
// Nothing is written to the baselines without --update failed|missing|force (--dry-run lists
// what would be written). Reports go to --out (results.json, junit.xml, failed/, index.html).
// Bad input of the run (a flag, the bounds or list file, --out) stops it before anything is
// rendered or written. Bad input of one scene (its file, its sidecar, args its technique
// refuses) is that scene's ERROR row in the reports; the other scenes still run. A baseline
// that cannot be used is its test's failure, repaired by --update failed|force.
// Exit: 1 a test failed; else 2 bad input; else 0 something passed; else 77 (every test
// skipped, or none selected), with a "SKIP: aa_regress: reason" line.
// README.md, "Regress your own scenes", is the walk-through.
#include "app/tool_main.h"
#include "config.h"
#include "core/errors.h"
#include "faults.h"
#include "regress.h"

#include <CLI/CLI.hpp>
#include <filesystem>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

fs::path own_folder() {
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    return ec ? fs::current_path() : exe.parent_path();
}

} // namespace

// The program's body, run once per process or once per request of a --batch worker.
static int run_program(int argc, char** argv) {
    CLI::App app{"aa_regress: regression-test a folder of scene files against the exact "
                 "reference and stored baselines",
                 "aa_regress"};
    aa::regress::Options o;
    std::string backends = "osmesa,egl";
    app.add_option("scenes_dir", o.scenes_dir, "folder of scene files (*.json)")->required();
    app.add_option("--backend", backends, "backends, comma-separated")->capture_default_str();
    app.add_option("--technique", o.techniques,
                   "techniques (repeatable; default: every sample, plus 'reference' where a "
                   "sidecar names it): " AA_REGRESS_TECHNIQUES ";reference");
    app.add_option("-j,--jobs", o.jobs, "tests run at once")->check(aa::IntegerIn(1, 64));
    app.add_option("--filter", o.filter,
                   "only tests whose scene/technique[.variant][/backend] matches this glob");
    app.add_option("--update", o.update,
                   "write baselines: failed (none matched), missing "
                   "(none yet) or force (every test that rendered)")
        ->check(CLI::IsMember({"failed", "missing", "force"}));
    app.add_flag("--dry-run", o.dry_run,
                 "with --update: list what would be written, write nothing");
    app.add_flag("--rerun-failed", o.rerun_failed,
                 "run only the tests that failed in --out's results.json");
    app.add_option("--baselines", o.baselines_dir,
                   "baseline folder (default SCENES_DIR/baselines)");
    app.add_option("--out", o.out_dir, "report folder")->capture_default_str();
    app.add_option("--bin", o.bin_dir, "folder of the technique programs (default: aa_regress's)");
    app.add_option("--bounds", o.bounds_file, "bounds of the exact-reference check")
        ->capture_default_str();
    // Test-only (tests/test_regress.py): a fault injected into every rendered image.
    app.add_option("--inject-fault", o.fault, "")
        ->group("")
        ->check(CLI::IsMember(aa::regress::kFaults));
    o.out_dir = "aa_regress_out";
    o.bounds_file = AA_REGRESS_BOUNDS_FILE;
    return aa::tool_main(app, argc, argv, [&] {
        if (o.dry_run && o.update.empty()) throw aa::BadInput("--dry-run: needs --update MODE");
        o.backends.clear();
        for (std::size_t at = 0; at <= backends.size();) {
            const std::size_t comma = std::min(backends.find(',', at), backends.size());
            const std::string b = backends.substr(at, comma - at);
            if (b != "osmesa" && b != "egl")
                throw aa::BadInput("--backend: '" + b + "' is not osmesa or egl");
            o.backends.push_back(b);
            at = comma + 1;
        }
        if (o.baselines_dir.empty()) o.baselines_dir = o.scenes_dir / "baselines";
        if (o.bin_dir.empty()) o.bin_dir = own_folder();
        return aa::regress::run(o);
    });
}

int main(int argc, char** argv) {
    return aa::program_main(argc, argv, run_program);
}
