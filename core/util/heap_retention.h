#ifndef RBPLAN_CORE_UTIL_HEAP_RETENTION_H_
#define RBPLAN_CORE_UTIL_HEAP_RETENTION_H_

// Process set-up for programs that plan: keep freed heap memory for reuse.
//
// Every plan builds its trees and frees them (core/planners/planner.h); a
// few hundred kilobytes per plan. With glibc's defaults the heap's top is
// given back to the kernel after each plan (brk shrinks above the 128 KiB
// trim threshold) and faulted in again by the next one; on this machine's
// hypervisor the TLB flush of each shrink cost ~20 % of a planner's CPU time
// (perf, docs/PERFORMANCE.md). Called once at the start of main(), before
// any thread exists; a no-op where the C library has no such settings.
namespace rbplan {

// Raises the trim and mmap thresholds (glibc mallopt) so that up to
// `retained_bytes` of freed memory stay in the process.
void RetainFreedHeapMemory(long retained_bytes = 256L << 20);

}  // namespace rbplan

#endif  // RBPLAN_CORE_UTIL_HEAP_RETENTION_H_
