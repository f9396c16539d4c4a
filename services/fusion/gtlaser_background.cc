#include "services/fusion/gtlaser_background.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"

namespace gtbench::fusion {

absl::StatusOr<BackgroundModel> BuildBackgroundModel(std::span<const GtLaserFrame> frames,
                                                     size_t laser_count,
                                                     const BackgroundOptions& options) {
  if (!(options.quantile >= 0.0 && options.quantile <= 1.0)) {
    return absl::InvalidArgumentError(
        StrCat("background quantile ", options.quantile, " is outside [0, 1]"));
  }
  if (!(options.margin_m >= 0.0) || !std::isfinite(options.margin_m)) {
    return absl::InvalidArgumentError(
        StrCat("background margin ", options.margin_m, " m must be finite and >= 0"));
  }
  if (options.max_frames == 0) {
    return absl::InvalidArgumentError("background max_frames is 0");
  }
  if (frames.empty()) return absl::InvalidArgumentError("no frames to learn the background from");
  GTB_RETURN_IF_ERROR(ValidateGtLaserFrames(frames, laser_count));

  // Evenly spread sample of frame indices, first and last included.
  const size_t n = std::min(options.max_frames, frames.size());
  std::vector<size_t> sample(n);
  for (size_t k = 0; k < n; ++k) {
    sample[k] = n == 1 ? 0 : k * (frames.size() - 1) / (n - 1);
  }
  const auto rank =
      static_cast<size_t>(std::floor(options.quantile * static_cast<double>(n - 1)));

  BackgroundModel model;
  model.margin_m = options.margin_m;
  model.range_m.resize(laser_count);
  constexpr float kNoReturn = std::numeric_limits<float>::infinity();
  std::vector<float> column(n);
  for (size_t l = 0; l < laser_count; ++l) {
    const size_t beams = frames[0].scans[l].ranges_m.size();
    model.range_m[l].resize(beams);
    for (size_t b = 0; b < beams; ++b) {
      for (size_t k = 0; k < n; ++k) {
        const PlanarScan& scan = frames[sample[k]].scans[l];
        const float r = scan.ranges_m[b];
        column[k] = IsValidReturn(scan, r) ? r : kNoReturn;
      }
      std::nth_element(column.begin(), column.begin() + static_cast<std::ptrdiff_t>(rank),
                       column.end());
      model.range_m[l][b] = column[rank];
    }
  }
  return model;
}

}  // namespace gtbench::fusion
