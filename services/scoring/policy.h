// Who may do what in a benchmark, and what each caller is shown: pure
// functions of the caller and the resources, so every rule of access and
// hidden data is in one file with its tests, and the gRPC adapter only asks.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "common/auth/principal.h"
#include "services/scoring/model.h"

namespace gtbench {

// The server's defaults where a benchmark sets none (0 in the benchmark).
struct QuotaDefaults {
  int submissions_per_24h = 5;
  int failed_per_24h = 10;
};

// Per submitter, benchmark and rolling 24 h; 0 means unlimited. Curators
// (baselines, re-runs) are not rate limited.
struct Quotas {
  int submissions = 0;
  int failed = 0;
};
Quotas QuotasFor(const Principal& caller, const Benchmark& benchmark,
                 const QuotaDefaults& defaults);

// FAILED_PRECONDITION when the benchmark is closed; PERMISSION_DENIED when a
// submitter marks a baseline. Messages name the field.
absl::Status MaySubmit(const Principal& caller, const Benchmark& benchmark,
                       const Submission& submission, std::string_view benchmark_name);

// Hidden ground truth (its trajectory, its hash, its per-pose errors) is for
// curators. Hashes would let anyone confirm a guess of the ground truth.
bool MaySeeGroundTruth(const std::optional<Principal>& caller, const Sequence& sequence);

// A failure reason: curators read it whole, the submitter reads it with
// anything about a hidden sequence cut (RedactForHidden), others not at all.
enum class ReasonView { kNone, kOwner, kFull };
ReasonView FailureReasonView(const std::optional<Principal>& caller, const Submission& submission);

// A score's alignment and per-pose errors: curators always, the submitter
// on public sequences.
bool MaySeeScoreDetail(const std::optional<Principal>& caller, const Submission& submission,
                       const Sequence& sequence);

// Per-pose errors, asked in two steps so that nobody but the submitter and
// curators learns anything about the submission's sequences from the errors:
// first PERMISSION_DENIED for anyone else, then for a hidden sequence.
absl::Status MayReadErrorSeries(const Principal& caller, const Submission& submission);
absl::Status MayReadErrorSeriesOn(const Principal& caller, const Submission& submission,
                                  const Sequence& sequence, std::string_view sequence_name);

}  // namespace gtbench
