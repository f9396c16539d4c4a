// What the offline registration commands (cloud-stats, filter, assemble,
// reconstruct, control-points) share on their command line: a flag's number
// parsed with the flag named, and the contract's error handling, one line
// "gtbench <command>: <message>" on stderr with exit code 2 for a bad flag or
// value (checked before any file is read) and 3 for rejected input.
#pragma once

#include <cmath>
#include <cstdlib>
#include <exception>
#include <ostream>
#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include <CLI/CLI.hpp>

#include "common/strings/str_cat.h"
#include "common/strings/text_safety.h"

namespace gtbench::registration {

inline constexpr int kExitOk = 0;
inline constexpr int kExitUsage = 2;
inline constexpr int kExitBadInput = 3;

inline absl::StatusOr<double> ParseFiniteFlag(std::string_view text, std::string_view flag) {
  const std::string token(text);
  char* end = nullptr;
  const double v = std::strtod(token.c_str(), &end);
  if (token.empty() || end != token.c_str() + token.size() || !std::isfinite(v)) {
    return absl::InvalidArgumentError(
        StrCat(flag, ": ", QuoteForMessage(text), " is not a finite number"));
  }
  return v;
}

// CLI11's own answer to --help (0) or a parse error (2).
inline int ParseFailure(CLI::App& app, const CLI::ParseError& e, std::ostream& out,
                        std::ostream& err) {
  const int code = app.exit(e, out, err);
  return code == 0 ? kExitOk : kExitUsage;
}

// Runs `run` after `validate`, mapping their failures to exit codes 2 and 3;
// the report goes to `out` on one line.
template <typename Options, typename Validate, typename Run>
int RunValidated(std::string_view command, const Options& options, Validate validate, Run run,
                 std::ostream& out, std::ostream& err) {
  if (const absl::Status usage = validate(options); !usage.ok()) {
    err << "gtbench " << command << ": " << usage.message() << "\n";
    return kExitUsage;
  }
  absl::StatusOr<std::string> report;
  try {
    report = run(options);
  } catch (const std::exception& e) {
    report = absl::InternalError(e.what());
  }
  if (!report.ok()) {
    err << "gtbench " << command << ": " << report.status().message() << "\n";
    return kExitBadInput;
  }
  out << *report << "\n";
  return kExitOk;
}

}  // namespace gtbench::registration
