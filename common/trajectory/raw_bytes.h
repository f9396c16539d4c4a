// The at-rest blob forms' byte plumbing (packed trajectories, packed
// covariances): values appended and loaded as their in-memory bytes,
// little-endian being the only byte order we build for.
#pragma once

#include <cstring>
#include <string>

namespace gtbench::internal {

template <typename T>
void AppendRaw(std::string* out, const T& value) {
  out->append(reinterpret_cast<const char*>(&value), sizeof(T));
}

// Precondition: `p` has sizeof(T) readable bytes.
template <typename T>
T LoadRaw(const char* p) {
  T value;
  std::memcpy(&value, p, sizeof(T));
  return value;
}

}  // namespace gtbench::internal
