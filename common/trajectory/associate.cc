#include "common/trajectory/associate.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string_view>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_format.h"
#include "common/trajectory/fresh_memory.h"

namespace gtbench {
namespace {

// Stamp arithmetic that cannot overflow whatever the inputs: the distance of
// two stamps as unsigned, a shifted stamp saturated at the int64 range (which
// no real stamp comes near).
uint64_t Distance(int64_t a, int64_t b) {
  return a >= b ? static_cast<uint64_t>(a) - static_cast<uint64_t>(b)
                : static_cast<uint64_t>(b) - static_cast<uint64_t>(a);
}

int64_t SaturatingAdd(int64_t a, int64_t b) {
  int64_t sum = 0;
  if (__builtin_add_overflow(a, b, &sum)) {
    return b > 0 ? std::numeric_limits<int64_t>::max() : std::numeric_limits<int64_t>::min();
  }
  return sum;
}

absl::Status CheckTrajectory(const Trajectory& t, std::string_view name) {
  if (t.rotations.size() != t.positions.size()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s trajectory has %d positions but %d rotations", name, t.positions.size(),
        t.rotations.size()));
  }
  if (t.has_stamps() && t.stamps_ns.size() != t.positions.size()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "%s trajectory has %d poses but %d stamps", name, t.positions.size(), t.stamps_ns.size()));
  }
  // Repeated stamps (real TUM and EuRoC files have a few) are matched as evo
  // matches them; only stamps going back in time are refused.
  for (size_t i = 1; i < t.stamps_ns.size(); ++i) {
    if (t.stamps_ns[i] < t.stamps_ns[i - 1]) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s stamps must not decrease: pose %d has %d ns after %d ns", name, i,
          t.stamps_ns[i], t.stamps_ns[i - 1]));
    }
  }
  return absl::OkStatus();
}

// Seconds to whole nanoseconds, rounded to the nearest: 0.01 s is 10'000'000 ns
// even though 0.01 has no exact binary form. Saturates far outside any stamp range.
absl::StatusOr<int64_t> SecondsToNs(double seconds, std::string_view name) {
  if (!std::isfinite(seconds)) {
    return absl::InvalidArgumentError(absl::StrFormat("%s must be finite, got %g", name, seconds));
  }
  constexpr double kLimit = 4.0e18;  // ~127 years, past any stamp difference that matters
  return static_cast<int64_t>(std::llround(std::clamp(seconds * 1e9, -kLimit, kLimit)));
}

// The double evo holds for a stamp read from decimal text (TUM seconds): the
// double nearest to ns * 1e-9, as numpy parses "1311868226.310950", without
// going through text. Below 2^53 ns one IEEE division of exact operands is
// correctly rounded; above, q + r / 1e9 is rounded onto the grid of the
// result's ulp in integers, ties to even as the parser does.
double DecimalSeconds(int64_t ns) {
  constexpr uint64_t kNsPerS = 1'000'000'000;
  const uint64_t magnitude = ns < 0 ? 0 - static_cast<uint64_t>(ns) : static_cast<uint64_t>(ns);
  double seconds = 0.0;
  if (magnitude < (uint64_t{1} << 53)) {
    seconds = static_cast<double>(magnitude) / 1e9;
  } else {
    const uint64_t q = magnitude / kNsPerS;  // >= 2^23, < 2^34
    const uint64_t r = magnitude % kNsPerS;  // < 2^30
    const int shift = 52 - (std::bit_width(q) - 1);  // the result's ulp is 2^-shift, shift >= 19
    const uint64_t scaled = r << shift;              // < 2^59
    uint64_t k = scaled / kNsPerS;
    const uint64_t rest = scaled % kNsPerS;
    if (2 * rest > kNsPerS || (2 * rest == kNsPerS && (k & 1) != 0)) ++k;
    seconds = static_cast<double>(q) + std::ldexp(static_cast<double>(k), -shift);
  }
  return ns < 0 ? -seconds : seconds;
}

// Within this of a tie, float64 seconds near 1e9 s (ulp 2.4e-7 s) may order
// two candidates either way; there evo's own arithmetic decides.
constexpr uint64_t kNearTieNs = 4'000;

// evo: diffs = |(stamps_2 + offset_2) - stamp_1| in float64 seconds, argmin
// taking the first of equal values. True when `earlier` wins over `later`.
bool EvoPrefersEarlier(int64_t earlier_ns, int64_t later_ns, int64_t driving_ns,
                       double offset_2_s) {
  const double stamp_1 = DecimalSeconds(driving_ns);
  const double earlier = std::abs((DecimalSeconds(earlier_ns) + offset_2_s) - stamp_1);
  const double later = std::abs((DecimalSeconds(later_ns) + offset_2_s) - stamp_1);
  return earlier <= later;
}

// The first index >= from whose stamp is >= t (stamps.size() if none).
size_t FirstStampAtOrAfter(const std::vector<int64_t>& stamps, size_t from, int64_t t) {
  size_t step = 1;
  size_t hi = from;
  while (hi < stamps.size() && stamps[hi] < t) {
    from = hi + 1;
    hi = from + step;
    step *= 2;
  }
  hi = std::min(hi, stamps.size());
  return static_cast<size_t>(std::lower_bound(stamps.begin() + static_cast<std::ptrdiff_t>(from),
                                              stamps.begin() + static_cast<std::ptrdiff_t>(hi), t) -
                             stamps.begin());
}

absl::StatusOr<PoseMatches> MatchByIndex(const Trajectory& ref, const Trajectory& est) {
  if (ref.size() != est.size()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "without stamps on both trajectories poses pair by index, which needs equal sizes: "
        "reference has %d poses, estimate has %d",
        ref.size(), est.size()));
  }
  if (ref.empty()) {
    return absl::InvalidArgumentError("nothing to associate: both trajectories are empty");
  }
  PoseMatches matches;
  matches.ref_ids.reserve(ref.size());
  internal::AdviseFreshBuffer(matches.ref_ids);
  for (size_t i = 0; i < ref.size(); ++i) matches.ref_ids.push_back(i);
  matches.est_ids.reserve(ref.size());
  internal::AdviseFreshBuffer(matches.est_ids);
  matches.est_ids.assign(matches.ref_ids.begin(), matches.ref_ids.end());
  return matches;
}

}  // namespace

// Mirrors evo's sync.associate_trajectories: the estimate drives unless the
// reference has strictly fewer poses (evo's `snd_longer` test), and each
// driving pose takes argmin |diff| over the other, a tie broken as evo's
// float64 seconds break it; the max diff is applied exactly in ns.
absl::StatusOr<PoseMatches> MatchPoses(const Trajectory& ref, const Trajectory& est,
                                       const AssociationOptions& options) {
  if (absl::Status s = CheckTrajectory(ref, "reference"); !s.ok()) return s;
  if (absl::Status s = CheckTrajectory(est, "estimate"); !s.ok()) return s;
  if (!ref.has_stamps() || !est.has_stamps()) return MatchByIndex(ref, est);

  auto max_diff = SecondsToNs(options.t_max_diff_s, "t_max_diff_s");
  if (!max_diff.ok()) return max_diff.status();
  if (*max_diff < 0) {
    return absl::InvalidArgumentError(
        absl::StrFormat("t_max_diff_s must not be negative, got %g", options.t_max_diff_s));
  }
  const uint64_t max_diff_ns = static_cast<uint64_t>(*max_diff);
  auto offset = SecondsToNs(options.t_offset_s, "t_offset_s");
  if (!offset.ok()) return offset.status();

  // The matching condition |t_ref - (t_est + offset)| <= max_diff, seen from
  // the driving side: a driving stamp s looks for the other's stamp nearest
  // to s + shift.
  const bool ref_drives = ref.size() < est.size();
  const Trajectory& driving = ref_drives ? ref : est;
  const Trajectory& other = ref_drives ? est : ref;
  const int64_t shift = ref_drives ? -*offset : *offset;
  // evo adds its offset to the longer trajectory's stamps, negated when that
  // is the reference.
  const double evo_offset_2_s = ref_drives ? options.t_offset_s : -options.t_offset_s;
  const std::vector<int64_t>& stamps = other.stamps_ns;

  PoseMatches matches;
  std::vector<size_t>& driving_ids = ref_drives ? matches.ref_ids : matches.est_ids;
  std::vector<size_t>& other_ids = ref_drives ? matches.est_ids : matches.ref_ids;
  driving_ids.reserve(driving.size());
  other_ids.reserve(driving.size());
  internal::AdviseFreshBuffer(driving_ids);
  internal::AdviseFreshBuffer(other_ids);

  // Driving stamps do not decrease, so each search starts where the last one
  // ended and gallops forward before bisecting: O(1) per pose when the rates
  // are alike, O(log n) at worst.
  size_t from = 0;
  for (size_t i = 0; i < driving.size(); ++i) {
    const int64_t target = SaturatingAdd(driving.stamps_ns[i], shift);
    from = FirstStampAtOrAfter(stamps, from, target);
    // Candidates: the last stamp below target and the first at or above it.
    // The nearer wins, exactly in ns; at a (near) tie evo's float seconds
    // decide, which is numpy's argmin keeping the first of equal diffs.
    size_t best = from;
    bool earlier = from == stamps.size();
    if (from > 0 && from < stamps.size()) {
      const uint64_t below = Distance(target, stamps[from - 1]);
      const uint64_t above = Distance(stamps[from], target);
      earlier = (above > below ? above - below : below - above) <= kNearTieNs
                    ? EvoPrefersEarlier(stamps[from - 1], stamps[from], driving.stamps_ns[i],
                                        evo_offset_2_s)
                    : below < above;
    }
    if (earlier) {
      // A repeated stamp matches its first pose (the search is rare: repeats are).
      best = from - 1;
      if (best > 0 && stamps[best - 1] == stamps[best]) {
        best = static_cast<size_t>(
            std::lower_bound(stamps.begin(), stamps.begin() + static_cast<std::ptrdiff_t>(best),
                             stamps[best]) -
            stamps.begin());
      }
    }
    if (Distance(stamps[best], target) > max_diff_ns) continue;

    driving_ids.push_back(i);
    other_ids.push_back(best);
  }

  if (driving_ids.empty()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "found no matching stamps between reference (%d poses) and estimate (%d poses) with "
        "t_max_diff_s %g and t_offset_s %g",
        ref.size(), est.size(), options.t_max_diff_s, options.t_offset_s));
  }
  return matches;
}

Trajectory SelectPoses(const Trajectory& trajectory, const std::vector<size_t>& ids) {
  Trajectory out;
  // Fresh buffers of up to ~100 MB: advised before the first write (fresh_memory.h).
  out.Reserve(ids.size(), trajectory.has_stamps());
  internal::AdviseFreshBuffer(out.positions);
  internal::AdviseFreshBuffer(out.rotations);
  internal::AdviseFreshBuffer(out.stamps_ns);
  out.positions.resize(ids.size());
  out.rotations.resize(ids.size());
  if (trajectory.has_stamps()) out.stamps_ns.resize(ids.size());
  for (size_t k = 0; k < ids.size(); ++k) {
    out.positions[k] = trajectory.positions[ids[k]];
    out.rotations[k] = trajectory.rotations[ids[k]];
    if (trajectory.has_stamps()) out.stamps_ns[k] = trajectory.stamps_ns[ids[k]];
  }
  return out;
}

bool IsIdentitySelection(const std::vector<size_t>& ids, size_t size) {
  if (ids.size() != size) return false;
  for (size_t k = 0; k < ids.size(); ++k) {
    if (ids[k] != k) return false;
  }
  return true;
}

absl::StatusOr<AssociatedTrajectories> Associate(const Trajectory& ref, const Trajectory& est,
                                                 const AssociationOptions& options) {
  absl::StatusOr<PoseMatches> matches = MatchPoses(ref, est, options);
  if (!matches.ok()) return matches.status();
  AssociatedTrajectories out;
  out.ref = SelectPoses(ref, matches->ref_ids);
  out.est = SelectPoses(est, matches->est_ids);
  out.ref_ids = std::move(matches->ref_ids);
  out.est_ids = std::move(matches->est_ids);
  return out;
}

}  // namespace gtbench
