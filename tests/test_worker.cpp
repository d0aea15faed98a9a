// The --batch worker and its client (core/worker.h) on a program whose runs end in every way a
// run can: a run's output and status are what the program alone gives; a run that exits or
// crashes ends its worker and the next run gets a new one; a run past its time limit is killed.
#include "core/parallel.h"
#include "core/worker.h"

#include <catch2/catch.hpp>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace {

std::string program() {
    if (const char* bin = std::getenv("AA_BIN_DIR")) return std::string(bin) + "/worker_program";
    return AA_WORKER_PROGRAM;
}

} // namespace

TEST_CASE("a worker's runs give what the program alone gives", "[worker]") {
    aa::worker::Client w(program());
    const auto r = w.run({"echo", "a", "b"});
    CHECK(r.rc == 0);
    CHECK(r.out == "a b\n");
    CHECK(r.err == "err\n");
    CHECK_FALSE(r.timed_out);
    CHECK(w.run({"status", "7"}).rc == 7);
    const auto alone = w.run_alone({"echo", "a", "b"});
    CHECK(alone.rc == r.rc);
    CHECK(alone.out == r.out);
    CHECK(alone.err == r.err);
    // The run's own folder, then the worker's again.
    const std::filesystem::path tmp = std::filesystem::temp_directory_path();
    CHECK(w.run({"cwd"}, 60, tmp.string()).out == std::filesystem::canonical(tmp).string() + "\n");
    CHECK(w.run({"cwd"}).out == std::filesystem::current_path().string() + "\n");
}

TEST_CASE("a run that ends its worker: its status, and a new worker for the next", "[worker]") {
    aa::worker::Client w(program());
    CHECK(w.run({"exit", "3"}).rc == 3);
    CHECK(w.run({"echo", "after", "exit"}).out == "after exit\n");
    CHECK(w.run({"crash"}).rc == 128 + SIGSEGV);
    const auto r = w.run({"echo", "after", "crash"});
    CHECK(r.rc == 0);
    CHECK(r.out == "after crash\n");
}

TEST_CASE("a run past its time limit is killed, and the worker starts again", "[worker]") {
    aa::worker::Client w(program());
    const auto r = w.run({"sleep", "30"}, 0.5);
    CHECK(r.timed_out);
    CHECK(r.rc == 124);
    CHECK(w.run({"echo", "again"}).out == "again\n");
}

TEST_CASE("what the worker cannot run it says, and goes on", "[worker]") {
    aa::worker::Client w(program());
    const auto r = w.run({"nonsense"});
    CHECK(r.rc == 2);
    CHECK(r.err.find("unknown request") != std::string::npos);
    CHECK(w.run({"status", "0"}).rc == 0);
}

TEST_CASE("parallel_for: a body's exception reaches the caller once every thread is done",
          "[parallel]") {
    // Thrown on whichever thread takes index 37: without the hand-over a worker thread's
    // exception ends the process (std::terminate), as does one on the calling thread while
    // the others are still joinable.
    for (int threads : {1, 2, 3}) {
        CHECK_THROWS_WITH(aa::parallel_for(
                              200,
                              [](int i) {
                                  if (i == 37) throw std::runtime_error("index 37");
                              },
                              threads),
                          "index 37");
    }
}
