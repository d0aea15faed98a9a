// Large arrays written once per render (the exact reference's, the window transform's) on
// transparent huge pages.
//
// A render allocates a few arrays of megabytes (window primitives, row lists, images) and
// touches every byte of them once. Fresh memory costs a page fault per 4 KiB page; on the
// virtual machines this project runs on that was measured at 10-40 us a page (2.4-10 ms per
// MiB), and with 2 MiB pages at 0.07-0.3 ms per MiB for the first tens of MiB, 1.4-1.7 beyond
// (the host's own state moves these). So arrays from 256 KiB (kHugeFrom) ask Linux for huge
// pages (madvise, honoured where /sys/kernel/mm/transparent_hugepage/enabled says "madvise"
// or "always"); elsewhere the advice is a no-op and nothing else changes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>
#ifdef __linux__
#include <sys/mman.h>
#endif

namespace aa {

inline constexpr std::size_t kHugePage = std::size_t(2) << 20;

// Advises huge pages for the whole 2 MiB pages inside [begin, begin + bytes) (none when the
// range holds none). For buffers whose allocator is not ours (std::vector members of the
// public structs): call after reserve, before the first write.
inline void advise_huge_pages(const void* begin, std::size_t bytes) {
#ifdef __linux__
    const auto b = reinterpret_cast<std::uintptr_t>(begin);
    const std::uintptr_t first = (b + kHugePage - 1) / kHugePage * kHugePage;
    const std::uintptr_t last = (b + bytes) / kHugePage * kHugePage;
    if (last > first) madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
#else
    (void)begin, (void)bytes;
#endif
}

// std::allocator, except that blocks of kHugeFrom or more are rounded up to whole 2 MiB
// pages, aligned and advised as huge pages (see above), and that resize() default-initializes:
// elements of trivial types are left unwritten (no zero-fill pass over fresh pages; every user
// writes each element). From 256 KiB, since a huge page's fault costs less than 64 small ones
// here (256 MiB of fresh memory touched: 15 ms on huge pages, 0.12 ms a page; 630 ms with
// them disabled, 9.6 us a page), and a 10k-triangle render (its row lists ~0.8 MB) went
// from 23.1 to 22.0 ms (medians of 9 interleaved refrast runs, against blocks from 2 MiB).
inline constexpr std::size_t kHugeFrom = kHugePage / 8;
template <class T>
struct HugePageAllocator {
    using value_type = T;
    HugePageAllocator() = default;
    template <class U>
    HugePageAllocator(const HugePageAllocator<U>&) {}

    T* allocate(std::size_t n) {
        const std::size_t bytes = n * sizeof(T);
        if (bytes < kHugeFrom) return static_cast<T*>(::operator new(bytes));
        const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
        void* p = std::aligned_alloc(kHugePage, rounded);
        if (!p) throw std::bad_alloc();
        advise_huge_pages(p, rounded);
        return static_cast<T*>(p);
    }
    void deallocate(T* p, std::size_t n) {
        if (n * sizeof(T) < kHugeFrom)
            ::operator delete(p);
        else
            std::free(p);
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        if constexpr (sizeof...(Args) == 0)
            ::new (static_cast<void*>(p)) U;
        else
            ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
    template <class U>
    bool operator==(const HugePageAllocator<U>&) const {
        return true;
    }
};

template <class T>
using HugeVector = std::vector<T, HugePageAllocator<T>>;

// std::allocator, except that resize() constructs nothing: for arrays of aggregates that their
// producer constructs element by element, on several threads (a serial resize would write and
// fault in the whole array on one thread first). The elements it adds are storage only, not
// yet objects: each must be constructed (placement new) before anything reads it, and the
// vector must not grow or copy them before then. The memory is std::allocator's
// (advise_huge_pages after reserve where it is large): aligning it as HugePageAllocator does
// took fresh pages where a freed block would have served.
template <class T>
struct ConstructLaterAllocator : std::allocator<T> {
    template <class U>
    struct rebind {
        using other = ConstructLaterAllocator<U>;
    };
    ConstructLaterAllocator() = default;
    template <class U>
    ConstructLaterAllocator(const ConstructLaterAllocator<U>&) {}

    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        // Trivially destructible: destroying the vector's slots does nothing, so slots that an
        // exception left unconstructed are never touched.
        static_assert(std::is_aggregate_v<U> && std::is_trivially_destructible_v<U>);
        if constexpr (sizeof...(Args) > 0)
            ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
    template <class U>
    bool operator==(const ConstructLaterAllocator<U>&) const {
        return true;
    }
};

} // namespace aa
