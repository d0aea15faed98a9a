// Small measurement helpers shared by the samples' frame timing and the benchmark tools.
#pragma once

#include <algorithm>
#include <ctime>
#include <vector>

namespace aa {

// The median (mean of the two middle values for an even count); 0 for no values.
inline double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// CPU time used so far by the whole process, every thread included (llvmpipe rasterises on its
// own threads), in ms: on a shared machine it grows with the work, not with the neighbours' load.
inline double process_cpu_ms() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

} // namespace aa
