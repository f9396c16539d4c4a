// What server-side jobs (registration) need of the store beyond its rows:
// a stored scan decoded back into a cloud, checked against the hash recorded
// at arrival, and the acquisitions a job writes back (a cloud encoded as its
// stream says, a pose), built the way a pushed one is.
#pragma once

#include <cstdint>
#include <string_view>

#include "absl/status/statusor.h"
#include "common/pointcloud/point_cloud.h"
#include "gtbench/v1/ingestion.pb.h"
#include "services/ingestion/ingestion_store.h"

namespace gtbench::ingestion {

// DATA_LOSS when the blob is missing or does not decode to what its row
// recorded. `where` ("scans acquisition 12") prefixes messages.
absl::StatusOr<PointCloud> ReadStoredCloud(const IngestionStore& store,
                                           const StoredAcquisition& acquisition,
                                           std::string_view where);

// A cloud acquisition for `stream` (a point-cloud stream): payload packed to
// float32, encoded with the stream's encoding and quantization.
absl::StatusOr<IncomingAcquisition> CloudAcquisition(const StreamRef& stream,
                                                     std::string_view gateway, int64_t seq,
                                                     int64_t device_time_ns,
                                                     int64_t receive_time_ns,
                                                     const PointCloud& cloud);

// A non-cloud acquisition for `stream` holding `payload`'s payload (a pose,
// odometry, ...), checked against the stream's kind as a pushed one is.
absl::StatusOr<IncomingAcquisition> PayloadAcquisition(const StreamRef& stream,
                                                       std::string_view gateway, int64_t seq,
                                                       int64_t device_time_ns,
                                                       int64_t receive_time_ns,
                                                       const v1::Acquisition& payload);

}  // namespace gtbench::ingestion
