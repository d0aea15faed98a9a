// Many runs in one process, as deqp-runner runs dEQP: `PROGRAM --batch` is a worker that reads
// one request per line on stdin,
//   {"args": ["--builtin", "wedges", "--json"], "cwd": "/tmp/x",
//    "stdout": "/tmp/w/3.out", "stderr": "/tmp/w/3.err"}          (all but args optional)
// runs the program's own main body IN THIS PROCESS with those arguments (fd 1 and 2 pointed at
// the named files, fd 0 at /dev/null, the working folder changed for the run), and answers on
// its own stdout, one line per request, in order:
//   {"rc": 0, "wall_s": 0.41, "cpu_s": 0.77}
// rc is what the program alone would return. A run that ends the process (exit(), a crash)
// ends the worker: the client sees the end of its answers, takes the process's status as the
// run's (128 + signal for a crash, as a shell reports it) and starts a new worker for the rest.
// The client also enforces time limits: past one it kills the worker.
//
// Why in-process: a process of this suite spends ~0.45 s starting (OpenImageIO's ~260 shared
// libraries, mapped and bound by the dynamic loader); a worker pays that once per batch. Each
// run builds its own CLI, scene, GL context and outputs, exactly as a fresh process does, so
// nothing but the loaded libraries outlives a run; tests/determinism.py checks that a batch's
// bytes equal fresh processes' bytes for every technique, in mixed order.
//
// The environment is the worker's for its whole life (Mesa reads GALLIUM_DRIVER once per
// process): a client that needs another environment starts another worker.
#pragma once

#include <functional>
#include <string>
#include <sys/types.h>
#include <vector>

namespace aa::worker {

// True for `PROGRAM --batch` (the only argument).
bool requested(int argc, char** argv);

// The worker loop: run(argc, argv) for each request, argv[0] kept. Returns 0 at the end of input.
int serve_requests(char* argv0, const std::function<int(int, char**)>& run);

struct RunResult {
    int rc = -1;
    std::string out, err;
    double wall_s = 0; // the run's own wall time, as the worker measured it
    bool timed_out = false;
};

// The client: a worker of one program, started on the first run and again after a run that
// ended it. Not thread-safe: one per thread.
class Client {
  public:
    explicit Client(std::string program);
    Client(const Client&) = delete;
    Client& operator=(const Client&) = delete;
    ~Client();

    // `PROGRAM args...` in folder `cwd` ("": the client's); past timeout_s the worker is killed
    // and the result says timed_out (rc 124, as timeout(1) reports). With AA_WORKER=0 in the
    // environment, or arguments that are not UTF-8 (a request is JSON), a process of its own.
    RunResult run(const std::vector<std::string>& args, double timeout_s = 600,
                  const std::string& cwd = "");
    // The same as a process of its own, never through a worker.
    RunResult run_alone(const std::vector<std::string>& args, const std::string& cwd = "") const;

  private:
    void start();
    void stop(bool kill);

    std::string program_;
    std::string scratch_; // the folder of the capture files
    pid_t pid_ = -1;
    int to_worker_ = -1, from_worker_ = -1;
    std::string pending_; // bytes read past the last answer line
    unsigned serial_ = 0;
};

} // namespace aa::worker
