#include "common/trajectory/packed.h"

#include <cstring>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "common/trajectory/raw_bytes.h"

namespace gtbench {
namespace {

constexpr char kMagic[4] = {'G', 'T', 'B', 'T'};
constexpr uint32_t kVersion = 1;
constexpr uint32_t kFlagStamps = 1;
constexpr size_t kHeaderBytes = 4 + 4 + 4 + 8;

using internal::AppendRaw;
using internal::LoadRaw;

}  // namespace

// Layout (little-endian, the only byte order we build for): magic "GTBT",
// u32 version, u32 flags, u64 n, then n int64 stamps (when flagged), 3n
// doubles positions, 9n doubles row-major rotations.
std::string PackTrajectory(const Trajectory& trajectory) {
  const uint64_t n = trajectory.size();
  const bool stamps = trajectory.has_stamps();
  std::string out;
  out.reserve(kHeaderBytes + n * ((stamps ? 8 : 0) + 12 * 8));
  out.append(kMagic, 4);
  AppendRaw(&out, kVersion);
  AppendRaw(&out, stamps ? kFlagStamps : 0u);
  AppendRaw(&out, n);
  if (stamps) out.append(reinterpret_cast<const char*>(trajectory.stamps_ns.data()), n * 8);
  for (const auto& p : trajectory.positions) out.append(reinterpret_cast<const char*>(p.data()), 24);
  for (const auto& R : trajectory.rotations) {
    const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> row_major = R;
    out.append(reinterpret_cast<const char*>(row_major.data()), 72);
  }
  return out;
}

absl::StatusOr<Trajectory> UnpackTrajectory(std::string_view bytes) {
  if (bytes.size() < kHeaderBytes || std::memcmp(bytes.data(), kMagic, 4) != 0) {
    return absl::DataLossError("packed trajectory: bad header");
  }
  const auto version = LoadRaw<uint32_t>(bytes.data() + 4);
  if (version != kVersion) {
    return absl::DataLossError(absl::StrCat("packed trajectory: unknown version ", version));
  }
  const bool stamps = (LoadRaw<uint32_t>(bytes.data() + 8) & kFlagStamps) != 0;
  const auto n = LoadRaw<uint64_t>(bytes.data() + 12);
  const uint64_t per_pose = (stamps ? 8 : 0) + 12 * 8;
  if (n > (bytes.size() - kHeaderBytes) / per_pose ||
      bytes.size() != kHeaderBytes + n * per_pose) {
    return absl::DataLossError("packed trajectory: size does not match pose count");
  }
  Trajectory trajectory;
  trajectory.Reserve(n, stamps);
  const char* p = bytes.data() + kHeaderBytes;
  if (stamps) {
    trajectory.stamps_ns.resize(n);
    std::memcpy(trajectory.stamps_ns.data(), p, n * 8);
    p += n * 8;
  }
  for (uint64_t i = 0; i < n; ++i, p += 24) {
    trajectory.positions.emplace_back(LoadRaw<double>(p), LoadRaw<double>(p + 8), LoadRaw<double>(p + 16));
  }
  for (uint64_t i = 0; i < n; ++i, p += 72) {
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> row_major;
    std::memcpy(row_major.data(), p, 72);
    trajectory.rotations.emplace_back(row_major);
  }
  return trajectory;
}

}  // namespace gtbench
