// aa_regress's outputs in its --out folder, for people and CI:
//   results.json  every test: status, messages, metrics, bounds, matched baseline, provenance
//                 (a bad scene's row: status "error" and its reason)
//   junit.xml     one <testcase> per test (CI test reports); bad input is an <error>
//   failed/<test>/ test.png, reference.png, baseline.png (the closest), diff_reference.png and
//                 diff_baseline.png (amplified: see write_reports), for CI artefacts
//   index.html    the failed tests side by side, flickering and as amplified diffs (static)
#pragma once

#include "regress.h"

#include <map>
#include <string>
#include <vector>

namespace aa::regress {

struct Summary {
    int pass = 0, warn = 0, fail = 0, skip = 0, xfail = 0, error = 0;
};

Summary write_reports(const Options& opt, const std::vector<Test>& tests,
                      const std::vector<Result>& results,
                      const std::map<std::string, Probe>& probes);

} // namespace aa::regress
