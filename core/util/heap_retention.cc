#include "core/util/heap_retention.h"

#include <algorithm>  // also defines __GLIBC__ on glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace rbplan {

void RetainFreedHeapMemory(long retained_bytes) {
#if defined(__GLIBC__)
  // Allocations below the mmap threshold come from the heap (and are reused);
  // 32 MiB covers every tree arena a plan reserves.
  constexpr long kMmapThreshold = 32L << 20;
  const int trim = static_cast<int>(std::min<long>(retained_bytes, 1L << 30));
  mallopt(M_TRIM_THRESHOLD, trim);
  mallopt(M_MMAP_THRESHOLD, static_cast<int>(kMmapThreshold));
#else
  (void)retained_bytes;
#endif
}

}  // namespace rbplan
