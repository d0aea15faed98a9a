// One process, many runs: `PROGRAM --serve` reads requests on stdin, one JSON object per line,
//   {"args": ["--builtin", "wedges", "--json"], "timeout_s": 600}
// and answers each with one JSON line on stdout, in order:
//   {"rc": 0, "stdout": "...", "stderr": "...", "wall_s": 0.41, "cpu_s": 0.77, "timed_out": false}
// exactly what running `PROGRAM ARGS...` as its own process would give (a failure, a SKIP, a
// crash: rc is the exit status, or 128 + signal).
//
// Why: every process that reads or writes an image file loads OpenImageIO (~0.45 s, mostly its
// dependencies' initialisers). The server loads the on-demand modules once (preload hooks) and
// then forks a child per request, so each run starts with them in memory. A child is a fresh
// copy of the server before any GL call (Mesa and its threads are started in the child), so a
// run sees the same state as a new process, and output bytes are the same.
// scripts/aa_serve.py is the client; the report and the test scripts use it.
#pragma once

#include <functional>

namespace aa::serve {

// True when argv asks for the server (`--serve` as the only argument).
bool requested(int argc, char** argv);

// Runs the server: for each request, forks and calls run(argc, argv) in the child with argv[0]
// kept and the request's args after it. Returns the server's exit status (0 at end of input,
// 2 for a request line that is not a request).
int run_server(int argc, char** argv, const std::function<int(int, char**)>& run);

// Registers work a server does once before its first fork (loading a module every child would
// otherwise load again). Called from static initialisers of the modules' loaders.
void add_preload(void (*hook)());

} // namespace aa::serve
