#include "core/memory.h"

#include <algorithm>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <sys/resource.h>

// (After a C library header: __GLIBC__ is defined by <features.h>, which they include.)
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace aa {

namespace {

// "Key:   1234 kB" from a /proc file, in bytes; -1 when absent.
double proc_kib(const char* file, const std::string& key) {
    std::ifstream in(file);
    std::string line;
    while (std::getline(in, line))
        if (line.rfind(key + ":", 0) == 0) {
            std::istringstream v(line.substr(key.size() + 1));
            double kib = -1;
            v >> kib;
            return kib < 0 ? -1 : kib * 1024.0;
        }
    return -1;
}

double read_number(const char* file) {
    std::ifstream in(file);
    double v = -1;
    if (!(in >> v)) return -1; // absent, or "max"
    return v;
}

} // namespace

double memory_available_bytes() {
    double avail = std::numeric_limits<double>::infinity();
    if (const double m = proc_kib("/proc/meminfo", "MemAvailable"); m >= 0) avail = m;
    const double vm_size = std::max(0.0, proc_kib("/proc/self/status", "VmSize"));
    const double vm_data = std::max(0.0, proc_kib("/proc/self/status", "VmData"));
    rlimit lim{};
    if (getrlimit(RLIMIT_AS, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY)
        avail = std::min(avail, std::max(0.0, double(lim.rlim_cur) - vm_size));
    if (getrlimit(RLIMIT_DATA, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY)
        avail = std::min(avail, std::max(0.0, double(lim.rlim_cur) - vm_data));
    // cgroup v2, the process's own group as mounted in a container.
    const double max = read_number("/sys/fs/cgroup/memory.max");
    const double cur = read_number("/sys/fs/cgroup/memory.current");
    if (max > 0 && cur >= 0) avail = std::min(avail, std::max(0.0, max - cur));
    return avail;
}

void retain_freed_memory() {
#if defined(__GLIBC__)
    // No block is mapped apart (an mmap threshold cannot exceed 32 MiB, and the exact
    // reference's arrays at 1M triangles are ~300 MB), and the heap never shrinks: every freed
    // byte serves a later allocation. refrast (to_window + exact render, 1024^2, one thread,
    // medians of 3 interleaved runs) with this against glibc's defaults: 10k triangles 41 against
    // 57 ms, 100k 134 against 156 ms, 1M 1.41 against 1.88 s; against a 32 MiB threshold with
    // trimming off, 1M took 1.46-1.59 s against 1.32-1.36 s (to_window and render only).
    mallopt(M_MMAP_MAX, 0);
    mallopt(M_TRIM_THRESHOLD, -1);
#endif
}

} // namespace aa
