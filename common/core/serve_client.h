// The C++ client of the suite's one-process-many-runs mode (core/serve.h), as
// scripts/aa_serve.py is the Python one: a program is started once with `--serve` (or the test
// run's pool server is used, $AA_SERVE_POOL), and every run is a request answered by a forked
// child. Used by aa_regress (one server per technique and worker) and by the CLI tests. What a
// child still pays per run: the fork, its GL context, the work and its files (aa_regress's
// figures are in the README, "Regress your own scenes"). AA_SERVE=0 runs every request as its
// own process instead (for comparison).
#pragma once

#include <cstdio>
#include <string>
#include <sys/types.h>
#include <vector>

namespace aa::serve {

struct RunResult {
    int rc = -1;
    std::string out, err;
    double wall_s = 0; // the child's own wall time, as the server measured it
};

class ServedProgram {
  public:
    explicit ServedProgram(std::string path) : path_(std::move(path)) {}
    ServedProgram(const ServedProgram&) = delete;
    ServedProgram& operator=(const ServedProgram&) = delete;
    ~ServedProgram() { stop(); }

    // `PROGRAM args...` in a fresh child, in folder `cwd` ("": the server's); rc 128 + signal
    // for a crash.
    RunResult run(const std::vector<std::string>& args, double timeout_s = 600,
                  const std::string& cwd = "");
    // The same as its own process, never through a server: for a run that needs none of the
    // modules a server loads at its start (a capability probe).
    RunResult run_alone(const std::vector<std::string>& args, const std::string& cwd = "") const;

  private:
    bool connect_pool();
    void start();
    void stop();

    std::string path_;
    pid_t pid_ = -1;
    std::FILE* to_server_ = nullptr;
    std::FILE* from_server_ = nullptr;
};

} // namespace aa::serve
