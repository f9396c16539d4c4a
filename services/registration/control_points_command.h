// `gtbench control-points`: the control-point error of a registered map
// against surveyed points (control_points.h), with the conventions of the
// other cloud commands: one JSON object on stdout, exit 2 for a bad flag
// (nothing read), 3 for a rejected file (its name and line in the message).
//   gtbench control-points --measured FILE --surveyed FILE [--align none|rigid] --json
#pragma once

#include <iosfwd>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

#include "services/registration/control_points.h"

namespace gtbench::registration {

struct ControlPointsOptions {
  std::string measured_path;  // --measured: the targets as found in the map
  std::string surveyed_path;  // --surveyed: the same targets by the total station
  ControlPointAlign align = ControlPointAlign::kNone;  // --align none|rigid
};

absl::Status ValidateControlPointsOptions(const ControlPointsOptions& options);

// Reads both files (at most 64 MiB each), compares, returns the JSON object
// (contract in services/registration/README.md).
absl::StatusOr<std::string> RunControlPoints(const ControlPointsOptions& options);

// argv[0] is the command name ("control-points").
int RunControlPointsCommandLine(int argc, const char* const* argv, std::ostream& out,
                                std::ostream& err);

}  // namespace gtbench::registration
