// Fresh buffers cost a page fault per 4 KiB on first write, ~10 us each on
// this VM: most of a 10^6-pose parse, and half of scoring a 21k-pose file.
// Told before the first write, the kernel backs a large buffer with
// transparent huge pages (512 times fewer faults) and faults a mid-sized one
// in with one call.
#pragma once

#include <cstddef>
#include <vector>

namespace gtbench::internal {

// For the whole pages inside [data, data + bytes), about to be written front
// to back: from 4 MiB on, madvise MADV_HUGEPAGE; from 64 KiB, MADV_POPULATE_WRITE
// (they are written anyway; one call is cheaper than a fault per page).
// Linux only; where refused, pages fault as before.
void AdviseFreshBuffer(void* data, size_t bytes);

template <typename T, typename Allocator>
void AdviseFreshBuffer(std::vector<T, Allocator>& v) {
  AdviseFreshBuffer(v.data(), v.capacity() * sizeof(T));
}

}  // namespace gtbench::internal
