// Process-wide allocator setting for programs that time their work.
#pragma once

namespace aa {

// Makes glibc's malloc keep the memory the process frees for its own reuse, instead of handing
// large blocks back to the kernel (munmap, or trimming the heap's top) and faulting fresh zeroed
// pages in on the next allocation. By default the cut-off between the two adapts to the blocks
// freed so far, so the cost of a frame depended on what the process had done before: on this
// suite's VMs, where first touching a page is slow, llvmpipe's per-frame allocations made a
// 16-pass plain frame take 84-106 ms after a fresh start and 58-62 ms once a 16 MiB reference
// image had been freed (perf_targets, target a; 193,000 vs 112,000 page faults per run). With
// this called first, both orders measure the same; refrast calls it before parsing, so the
// parsed scene's memory serves the render (memory.cpp: the measured gain). No effect with
// other C libraries.
void retain_freed_memory();

// The bytes this process may still allocate, as far as the system tells: the kernel's
// MemAvailable, lowered by the address-space and data limits (setrlimit) and a cgroup's
// memory.max. Infinity when none is known. For refusing, before any work, a run that cannot fit.
double memory_available_bytes();

} // namespace aa
