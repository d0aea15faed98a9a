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
    // Setting them switches glibc's adaptive thresholds off. 32 MiB is the largest mmap
    // threshold glibc accepts on 64-bit (larger values are refused): blocks above it (a 2048^2
    // float image and up) are still mapped and unmapped each time.
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
}

} // namespace aa
