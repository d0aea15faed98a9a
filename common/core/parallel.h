// A minimal parallel-for over an index range, used by the reference rasterizer and the image
// tools. Work is split into interleaved chunks; each index is processed exactly once, so results
// written per index are identical whatever the thread count.
#pragma once
#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace aa {

// Number of worker threads: AA_THREADS if set (>=1), else the hardware concurrency.
inline int default_thread_count() {
    if (const char* env = std::getenv("AA_THREADS")) {
        int n = std::atoi(env);
        if (n >= 1) return n;
    }
    return std::max(1u, std::thread::hardware_concurrency());
}

// Calls body(i) for every i in [0, n), on `threads` threads (0 = default_thread_count()).
// Each thread calls a copy of body of its own: a closure of more than a few references lives
// on the heap, among the calling thread's own allocations, and a thread reading its captures
// for every index shares cache lines with that thread's writes there. to_window's loop (100k
// triangles, a warm repeat, the 2-vCPU VM) took 8.5 ms on 2 threads as on 1 through the shared
// closure, 4.8 ms with a copy each.
// An exception from body, on any thread, stops the remaining indices from being started and
// is rethrown here once every thread has finished (the first one thrown, if several are):
// as on one thread, not std::terminate.
inline void parallel_for(int n, const std::function<void(int)>& body, int threads = 0) {
    if (threads <= 0) threads = default_thread_count();
    threads = std::min(threads, std::max(n, 1));
    if (threads == 1) {
        for (int i = 0; i < n; ++i) body(i);
        return;
    }
    std::atomic<int> next{0};
    std::exception_ptr failure;
    std::mutex failure_lock;
    constexpr int chunk = 4;
    auto worker = [&] {
        try {
            const std::function<void(int)> own = body;
            for (int start; (start = next.fetch_add(chunk)) < n;)
                for (int i = start; i < std::min(n, start + chunk); ++i)
                    own(i);
        } catch (...) {
            next = n; // no further chunk is taken
            const std::lock_guard<std::mutex> hold(failure_lock);
            if (!failure) failure = std::current_exception();
        }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
    if (failure) std::rethrow_exception(failure);
}

} // namespace aa
