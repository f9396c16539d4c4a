// One fusion run as the service does it: read the request's streams from the
// ingestion store, turn them into sources, fuse, and publish the trajectory
// with its covariances as a new GT version of a scoring sequence. Repeating
// a run that already published (a restart between publishing and recording
// the outcome) finds its trajectory current and adds no version.
#pragma once

#include <functional>
#include <string_view>

#include "absl/status/statusor.h"
#include "gtbench/v1/fusion.pb.h"
#include "services/ingestion/ingestion_store.h"
#include "services/scoring/scoring_store.h"

namespace gtbench::fusion {

struct FusionJobDeps {
  ingestion::IngestionStore& ingestion;
  ScoringStore& scoring;
  // After a new GT version: wake the scoring workers, refresh rankings.
  std::function<void()> on_published;
};

// Progress in [0, 1] and a stage for people; a non-OK answer (cancelled,
// lease lost) stops the run with that status.
using FusionProgress = std::function<absl::Status(double, std::string_view)>;

// Checks what can be checked before queueing: sources named, each stream
// exists with a kind fusion reads, the publish target exists. Errors name
// the field (`sources[2].stream`).
absl::Status CheckFusionRequest(const v1::FusionRequest& request, const FusionJobDeps& deps);

absl::StatusOr<v1::FusionResult> RunFusion(const v1::FusionRequest& request,
                                           const FusionJobDeps& deps,
                                           const FusionProgress& progress);

}  // namespace gtbench::fusion
