// Heap-allocation counter for the benchmarks: how many malloc-family calls a frame costs.
//
// alloc_counter.cpp defines malloc, calloc, realloc, posix_memalign, aligned_alloc and memalign in
// the benchmark executable. ELF symbol interposition makes every library in the process
// (OpenCV, libstdc++'s operator new) call these, which count and forward to glibc's own
// __libc_* entry points. valgrind cannot run OpenCV's CPU-dispatched code on this machine, so this
// is the check behind the "allocations per frame" counters of `make bench`.
#pragma once

#include <cstdint>

namespace horizon::bench {
// Allocation calls (any thread) since the process started.
uint64_t allocation_count();
}  // namespace horizon::bench
