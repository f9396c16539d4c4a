// Acquisitions of an ingestion stream turned into the smoother's sources:
// pose streams into pose rows (the stream's default covariance where an
// acquisition has none), prism readings into theodolite triplet poses, wheel
// counters (wrapping uint32) into cumulative ticks; each with its clock
// mapped onto the reference (receive) clock as the request says.
#pragma once

#include <map>
#include <span>
#include <vector>
#include <string>

#include "absl/status/statusor.h"
#include "gtbench/v1/fusion.pb.h"
#include "gtbench/v1/ingestion.pb.h"
#include "services/fusion/gtlaser.h"
#include "services/fusion/prism_pose.h"
#include "services/fusion/sources.h"

namespace gtbench::fusion {

// The stamp rows carry (device or receive time) and the clock that maps it.
// FIT_RECEIVE needs two distinct device times (INVALID_ARGUMENT otherwise).
absl::StatusOr<ClockModel> MapClock(const v1::FusionSource& source,
                                    std::span<const v1::Acquisition> acquisitions);
int64_t RowStamp(const v1::FusionSource& source, const v1::Acquisition& acquisition);

// Errors name the stream and the acquisition's sequence number.
absl::StatusOr<Source<Pose6Row>> Pose6Source(const v1::FusionSource& source,
                                             std::span<const v1::Acquisition> acquisitions);
absl::StatusOr<Source<Pose3Row>> Pose3Source(const v1::FusionSource& source,
                                             std::span<const v1::Acquisition> acquisitions);
absl::StatusOr<WheelSource> WheelStreamSource(const v1::FusionSource& source,
                                              std::span<const v1::Acquisition> acquisitions);

struct PrismStreamResult {
  Source<Pose6Row> poses;  // T_station_scanner per usable triplet
  PrismSessionReport report;
  size_t readings_skipped = 0;  // instrument errors, angles-only readings
};
// Readings of p0, p1, p2 (targets "p0".."p2") within the triplet window
// form a triplet stamped at its last reading; a fourth reading of a target
// already held replaces it (the instrument re-measured).
absl::StatusOr<PrismStreamResult> PrismSource(const v1::FusionSource& source,
                                              std::span<const v1::Acquisition> acquisitions);

struct GtLaserStreamResult {
  Source<Pose3Row> poses;
  size_t frames = 0, incomplete_frames = 0;
  std::map<std::string, int64_t> failures;  // by GtLaserFailureName
};
// `lasers[i]` are laser i's scans (the source's stream first), each in
// device-time order. Frames are anchored on laser 0's scans; the clock is
// laser 0's.
absl::StatusOr<GtLaserStreamResult> GtLaserSource(
    const v1::FusionSource& source, std::span<const std::vector<v1::Acquisition>> lasers);

// A prism reading's position in the station frame (E, N, H): its
// coordinates when the instrument gave them, else from Hz (clockwise from
// north), zenith angle V and slope distance.
std::optional<Eigen::Vector3d> PrismPosition(const v1::PrismPayload& prism);

}  // namespace gtbench::fusion
