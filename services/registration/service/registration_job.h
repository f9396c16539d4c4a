// Registration as the service does it, without gRPC: a pair registered
// while the caller waits, and a dataset's scan sequence registered,
// optimised and written back into the dataset (the scanner poses as a
// pose-6dof stream, the globally consistent cloud as a point-cloud stream).
// A re-run of a sequence that already wrote its outputs (a restart between
// storing and recording the outcome) finds them and writes nothing.
#pragma once

#include <cstdint>
#include <functional>
#include <string_view>

#include "absl/status/statusor.h"
#include "gtbench/v1/registration.pb.h"
#include "services/ingestion/ingestion_store.h"
#include "services/registration/service/scan_streams.h"

namespace gtbench::registration {

struct RegistrationJobDeps {
  ingestion::IngestionStore& ingestion;
  int max_threads = 1;  // a request's thread count is capped here
};

// Budgets that keep one job inside memory: points per stored cloud read
// whole, scans per sequence, points registered in all (after the voxel
// grid), points (or voxels) in a map.
inline constexpr int64_t kMaxCloudPoints = 10'000'000;
inline constexpr size_t kMaxSequenceScans = 500;
inline constexpr size_t kMaxSequencePoints = 20'000'000;
inline constexpr size_t kMaxMapPoints = 20'000'000;

absl::StatusOr<v1::PairRegistration> RegisterPair(const v1::RegisterPairRequest& request,
                                                  const RegistrationJobDeps& deps,
                                                  ReadAccess access);

// What can be checked before queueing: streams exist with the right kinds,
// the outputs are new or empty, 2..500 scans in the window, settings valid.
// Errors name the field (`request.pose_stream`).
absl::Status CheckSequenceRequest(const v1::SequenceRegistrationRequest& request,
                                  const RegistrationJobDeps& deps);

// Progress in [0, 1] and a stage; a non-OK answer stops the run with it.
using RegistrationProgress = std::function<absl::Status(double, std::string_view)>;

// `operation_id` names the outputs' gateway ("registration.<id>"), which is
// how a re-run recognises what it stored before.
absl::StatusOr<v1::SequenceRegistrationResult> RunSequenceRegistration(
    const v1::SequenceRegistrationRequest& request, int64_t operation_id,
    const RegistrationJobDeps& deps, const RegistrationProgress& progress);

}  // namespace gtbench::registration
