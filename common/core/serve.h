// One process, many runs: `PROGRAM --serve` reads requests on stdin, one JSON object per line,
//   {"args": ["--builtin", "wedges", "--json"], "timeout_s": 600, "cwd": "/tmp/x",
//    "env": {"AA_THREADS": "2"}}                       (all but args optional)
// and answers each with one JSON line on stdout, in order:
//   {"rc": 0, "stdout": "...", "stderr": "...", "wall_s": 0.41, "cpu_s": 0.77, "timed_out": false}
// exactly what running `PROGRAM ARGS...` as its own process would give (a failure, a SKIP, a
// crash: rc is the exit status, or 128 + signal; past timeout_s the child is killed and
// timed_out is true). A line that is not a request is answered with rc 2 and its reason.
//
// Why: every process that reads or writes an image file loads OpenImageIO (~0.45 s CPU, mostly
// the dynamic loader binding its ~260 libraries). The server loads the on-demand modules once
// (add_module; with AA_SERVE_LAZY=1 only once a child has needed each) and forks a child per
// request, so runs start with them in memory. A child is a fresh copy of the server before any GL
// call (contexts and Mesa's threads are made in the child), so a run sees the state of a new
// process, and writes the same bytes (tests/determinism.py checks served against alone).
// scripts/aa_serve.py is the client; the report and the test scripts use it.
#pragma once

#include <functional>

namespace aa::serve {

// True when argv asks for the server (`--serve` as the only argument).
bool requested(int argc, char** argv);

// True for `PROGRAM --serve-socket PATH`: the same server on a Unix socket, for a pool of
// servers shared by many clients (the test suite's, scripts/aa_serve.py): each connection gets
// its own request loop in a forked handler. It exits on SIGTERM or after ten idle minutes.
bool socket_requested(int argc, char** argv);

// Runs the server: for each request, forks and calls run(argc, argv) in the child with argv[0]
// kept and the request's args after it. Returns 0 at the end of input, 1 if stdout closes.
int run_server(int argc, char** argv, const std::function<int(int, char**)>& run);
int run_socket_server(int argc, char** argv, const std::function<int(int, char**)>& run);

// Registers a module loaded on demand (the image codec, libOSMesa); `load` loads it in this
// process. Called from static initialisers of the modules' loaders; returns the module's id.
int add_module(void (*load)());

// A module's loader calls this once it has loaded the module. In a server's child it tells the
// server, which loads the module itself after that child: later children start with it in
// memory. Elsewhere it does nothing.
void module_loaded(int id);

} // namespace aa::serve
