#include "core/startup.h"

#include "core/timing.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fcntl.h>
#include <string>
#include <unistd.h>

namespace aa::startup {
namespace {

struct Record {
    std::string program;
    double pre_main_ms = 0.0;
    double load_ms = 0.0;
    std::chrono::steady_clock::time_point entered;
    pid_t pid = 0;
};
Record g_record;
bool g_registered = false;

void append_record() {
    const char* path = std::getenv("AA_STARTUP_LOG");
    if (!path || !*path || g_record.pid != getpid()) return;
    g_record.pid = 0; // once
    const double run_ms = std::chrono::duration<double, std::milli>(
                              std::chrono::steady_clock::now() - g_record.entered)
                              .count();
    char line[512];
    const int n =
        std::snprintf(line, sizeof line,
                      "{\"program\":\"%s\",\"pre_main_ms\":%.3f,\"load_ms\":%.3f,"
                      "\"run_ms\":%.3f}\n",
                      g_record.program.c_str(), g_record.pre_main_ms, g_record.load_ms, run_ms);
    if (n <= 0 || n >= int(sizeof line)) return;
    // One write() with O_APPEND: lines of processes running in parallel never interleave.
    const int fd = open(path, O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) return;
    [[maybe_unused]] const ssize_t written = write(fd, line, std::size_t(n));
    close(fd);
}

} // namespace

void main_entered(const char* program) {
    g_record.program = program;
    g_record.pre_main_ms = process_cpu_ms();
    g_record.load_ms = 0.0;
    g_record.entered = std::chrono::steady_clock::now();
    g_record.pid = getpid();
    if (!g_registered) {
        g_registered = true;
        std::atexit(append_record);
    }
}

void write_record() {
    append_record();
}

void add_load_ms(double ms) {
    g_record.load_ms += ms;
}

} // namespace aa::startup
