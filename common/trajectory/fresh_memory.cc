#include "common/trajectory/fresh_memory.h"

#include <cstddef>
#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace gtbench::internal {
namespace {

// Below this a buffer spans at most a huge page or two: nothing to gain.
constexpr size_t kMinAdvisedBytes = size_t{4} << 20;
// From here to kMinAdvisedBytes the pages are faulted in by one call instead
// of one fault each: 4 MiB took 10-14 ms touched page by page on this VM,
// 4.4-5.7 ms populated.
constexpr size_t kMinPopulatedBytes = size_t{64} << 10;

}  // namespace

void AdviseFreshBuffer(void* data, size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  if (data == nullptr || bytes < kMinPopulatedBytes) return;
  const auto page = static_cast<uintptr_t>(sysconf(_SC_PAGESIZE));
  // Only pages wholly inside the buffer: its neighbours belong to others.
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(data) + page - 1) / page * page;
  const uintptr_t end = (reinterpret_cast<uintptr_t>(data) + bytes) / page * page;
  if (end <= begin) return;
  // Advice only: where THP is off or the call fails, pages fault as before.
  if (bytes >= kMinAdvisedBytes) {
    madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
    return;
  }
#if defined(MADV_POPULATE_WRITE)
  madvise(reinterpret_cast<void*>(begin), end - begin, MADV_POPULATE_WRITE);
#endif
#else
  (void)data;
  (void)bytes;
#endif
}

}  // namespace gtbench::internal
