// Page advice for large arrays touched once in order (a track's frames, the condensed
// distance matrix): in 4 KiB pages the first touch of each page (a fault) can cost more
// than the work on it, and strided reads miss the TLB. Where the kernel declines huge
// pages (on the machine of the figures in bench/: AnonHugePages stays 0), populating the
// pages in one call still saves a trap per page (~8 us each under its hypervisor).
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <cstdint>

namespace fapx {

inline constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;

// madvise(advice) over the whole pages of page_bytes inside [data, data + bytes). Advice
// only: the kernel may decline (an old one may not know the advice), nothing else changes.
inline void advise_whole_pages(void* data, std::size_t bytes, std::uintptr_t page_bytes,
                               int advice) {
  const auto first = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t begin = (first + page_bytes - 1) & ~(page_bytes - 1);
  const std::uintptr_t end = (first + bytes) & ~(page_bytes - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, advice);
}

// Advises huge pages for the whole 2 MiB pages inside [data, data + bytes).
inline void advise_huge_pages(void* data, std::size_t bytes) {
#ifdef MADV_HUGEPAGE
  advise_whole_pages(data, bytes, kHugePageBytes, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

// Maps the whole pages inside [data, data + bytes) writable now, in one system call
// (MADV_POPULATE_WRITE, Linux 5.14), instead of one fault per page at first touch. Only for
// memory about to be written in full.
inline void populate_for_writing(void* data, std::size_t bytes) {
#ifdef MADV_POPULATE_WRITE
  advise_whole_pages(data, bytes, 4096, MADV_POPULATE_WRITE);
#else
  (void)data;
  (void)bytes;
#endif
}

}  // namespace fapx
