// What a process spends before doing its work, logged for the start-up benchmark.
//
// With $AA_STARTUP_LOG naming a file, every program appends one JSON line to it at exit:
//   {"program", "pre_main_ms", "load_ms", "run_ms"}
// pre_main_ms is the CPU time the process had used when main() began: the dynamic loader and
// the static initialisers of every library it links, i.e. the start-up cost. load_ms is time
// spent later loading modules on demand (the image codec, image/codec.h; CPU ms as well),
// counted as start-up too. run_ms is main() to exit, wall. CPU rather than wall time because on
// a busy machine the wall time of mapping 260 libraries mostly measures the neighbours' load.
// scripts/startup_bench.py reads the log.
#pragma once

namespace aa::startup {

// Called when a program's main begins (tool_main and SampleApp::run do it). Idempotent per
// process; a forked server child (core/serve.h) calls it again to start its own record.
void main_entered(const char* program);

// Appends this process's record now (at most once per process); exit does it otherwise. A
// forked server child calls it before _exit, which skips the exit handlers.
void write_record();

// Adds CPU time spent loading a module on demand.
void add_load_ms(double ms);

} // namespace aa::startup
