// Runs a program of the suite many times through one `PROGRAM --batch` worker
// (core/worker.h, the client aa_regress uses too): the CLI tests start the image module once per
// program instead of once per case. A run in the worker gives what the program alone gives
// (exit status, stdout, stderr); the determinism suite checks the bytes.
#pragma once

#include "core/worker.h"

#include <sstream>
#include <string>
#include <vector>

namespace aa::test {

struct ProgramRun {
    int status = -1;
    std::string out, err;
};

class BatchedProgram {
  public:
    explicit BatchedProgram(std::string path) : client_(std::move(path)) {}

    // Runs `PROGRAM args` in `cwd`; args are split on spaces (the tests quote nothing).
    ProgramRun run(const std::string& cwd, const std::string& args) {
        std::vector<std::string> argv;
        std::istringstream words(args);
        for (std::string w; words >> w;)
            argv.push_back(w);
        const worker::RunResult r = client_.run(argv, 300, cwd);
        return {r.rc, r.out, r.err};
    }

  private:
    worker::Client client_;
};

} // namespace aa::test
