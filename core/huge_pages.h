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

// Advises huge pages for the whole 2 MiB pages inside [data, data + bytes). Advice only:
// the kernel may decline, and nothing else changes.
inline void advise_huge_pages(void* data, std::size_t bytes) {
#ifdef MADV_HUGEPAGE
  const auto first = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t begin = (first + kHugePageBytes - 1) & ~(kHugePageBytes - 1);
  const std::uintptr_t end = (first + bytes) & ~(kHugePageBytes - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

// Maps the whole pages inside [data, data + bytes) writable now, in one system call
// (MADV_POPULATE_WRITE, Linux 5.14), instead of one fault per page at first touch. Only for
// memory about to be written in full. Advice only: an older kernel refuses, nothing changes.
inline void populate_for_writing(void* data, std::size_t bytes) {
#ifdef MADV_POPULATE_WRITE
  constexpr std::uintptr_t kPage = 4096;
  const auto first = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t begin = (first + kPage - 1) & ~(kPage - 1);
  const std::uintptr_t end = (first + bytes) & ~(kPage - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_POPULATE_WRITE);
#else
  (void)data;
  (void)bytes;
#endif
}

}  // namespace fapx
