#include "core/memory.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace aa {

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
