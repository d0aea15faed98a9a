// Runs a program of the suite many times through one `PROGRAM --serve` process
// (core/serve_client.h, the client aa_regress uses too): the CLI tests start the image module
// once per program instead of once per case, or not at all when the test run has a pool of
// servers ($AA_SERVE_POOL, tests/serve_pool.cmake). A served run gives what the program alone
// gives (exit status, stdout, stderr); the determinism suite checks the bytes.
#pragma once

#include "core/serve_client.h"

#include <sstream>
#include <string>
#include <vector>

namespace aa::test {

struct ServedRun {
    int status = -1;
    std::string out, err;
};

class ServedProgram {
  public:
    explicit ServedProgram(std::string path) : client_(std::move(path)) {}

    // Runs `PROGRAM args` in `cwd`; args are split on spaces (the tests quote nothing).
    ServedRun run(const std::string& cwd, const std::string& args) {
        std::vector<std::string> argv;
        std::istringstream words(args);
        for (std::string w; words >> w;)
            argv.push_back(w);
        const serve::RunResult r = client_.run(argv, 300, cwd);
        return {r.rc, r.out, r.err};
    }

  private:
    serve::ServedProgram client_;
};

} // namespace aa::test
