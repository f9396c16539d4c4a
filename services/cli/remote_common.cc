#include "services/cli/remote_common.h"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <random>

#include "common/strings/text_safety.h"
#include "services/cli/exit_codes.h"

namespace gtbench::cli {

int Usage(std::string_view message) {
  std::cerr << "gtbench: " << message << "\n";
  return kExitUsage;
}

namespace {

// "{collection}/{id}", or `id` itself when it is that already.
std::string NameIn(std::string_view collection, const std::string& id) {
  const std::string prefix = std::string(collection) + "/";
  return id.rfind(prefix, 0) == 0 ? id : prefix + id;
}

}  // namespace

std::string BenchmarkNameOf(const std::string& id) { return NameIn("benchmarks", id); }
std::string SubmissionNameOf(const std::string& id) { return NameIn("submissions", id); }
std::string TokenNameOf(const std::string& id) { return NameIn("tokens", id); }
std::string OperationNameOf(const std::string& id) { return NameIn("operations", id); }
std::string DatasetNameOf(const std::string& id) { return NameIn("datasets", id); }

std::string SequenceNameOf(const std::string& benchmark, const std::string& id) {
  return BenchmarkNameOf(benchmark) + "/sequences/" + id;
}

std::string StreamNameOf(const std::string& dataset, const std::string& id) {
  return DatasetNameOf(dataset) + "/streams/" + id;
}

std::string_view LastPathSegment(std::string_view name) {
  const size_t slash = name.rfind('/');
  return slash == std::string_view::npos ? name : name.substr(slash + 1);
}

std::optional<std::string> Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::string content(std::istreambuf_iterator<char>(in), {});
  if (in.bad()) return std::nullopt;
  return content;
}

std::string RandomIdempotencyKey() {
  std::random_device device;
  std::string key;
  for (int i = 0; i < 4; ++i) {
    char buf[9];
    std::snprintf(buf, sizeof buf, "%08x", static_cast<unsigned>(device()));
    key += buf;
  }
  return key;
}

std::string Shown(std::string_view text) { return EscapeForTerminal(text); }

}  // namespace gtbench::cli
