// Scores one submission: every metric of its benchmark on every sequence it
// has a trajectory for, against the sequence's current ground truth.
#pragma once

#include <vector>

#include "absl/status/statusor.h"
#include "services/scoring/model.h"
#include "services/scoring/score_interval.h"
#include "services/scoring/scoring_store.h"

namespace gtbench {

// A domain failure (nothing associates, degenerate alignment) comes back as
// an error marked as the submission's fault (IsSubmissionFault), which becomes
// its failure reason; any other error (a database or blob read, writing a
// series) is infrastructure, and the job is retried.
// Where the sequence's GT version has covariances, each score also gets its
// interval from GT draws (score_interval.h), seeded by (submission id,
// sequence, GT version); a draw on which the metric fails is left out, and
// with no draw left the score has no interval.
absl::StatusOr<std::vector<Score>> ScoreSubmission(ScoringStore& store, const Benchmark& benchmark,
                                                   const Submission& submission,
                                                   const ScoreIntervalOptions& intervals = {});

bool IsSubmissionFault(const absl::Status& status);

}  // namespace gtbench
