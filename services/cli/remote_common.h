// What the remote subcommands share: their flags, resource-name helpers, and
// the rule that text from the server is escaped before a terminal sees it.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "services/cli/client.h"

namespace gtbench::cli {

// The dataset, stream, acquisition, cloud and import commands' flags.
struct DatasetFlags {
  std::string dataset, stream, title, location, notes;
  std::string structure = "unspecified", setting = "unspecified", dynamics = "unspecified",
              lighting = "unspecified";
  std::string kind, device, frame, encoding = "draco";
  int quantization_bits = 0;
  std::optional<int64_t> from_ns, to_ns;
  bool payloads = false;
  uint64_t seq = 0;
  std::string gateway;  // cloud export: which gateway's acquisition; import: who pushes
  std::string cloud_format = "ply", out;
  // import
  std::string path, layout = "auto", times, pose_stream, stamp_unit = "s";
  std::vector<std::string> topics;
  int64_t start_ns = 0, period_ns = 0;
  bool skip_non_finite = false;
};

// One struct for every remote subcommand; CLI11 fills the fields the chosen
// command declares, the rest keep their defaults.
struct Flags {
  ConnectionFlags connection;
  std::string benchmark, id, display_name, description, primary, row_policy = "best";
  std::vector<std::string> metrics, trajectories, metadata;
  std::string gt, format = "auto", method, paper_url, code_url, name, owner, role = "submitter";
  std::string covariance;       // sequence add|replace-gt: per-pose covariance CSV
  std::string idempotency_key;  // submit; empty: a random one per invocation
  std::string label;            // token create
  int64_t ttl_seconds = 0;      // token create; 0: never expires
  bool additional = false;      // token create: one more for an existing owner
  int quota = 0, failed_quota = 0, page_size = 0, retries = 3;
  std::optional<double> min_hidden_pose_share, min_hidden_duration_share;
  bool hidden = false, json = false, full = false, wait = false, baseline = false, all = false;
  bool allow_repeated_stamps = false;
  DatasetFlags data;
  std::string request_file, request_id, kind;  // fusion start, operation list
  double wait_s = 0;                           // operation wait: at most this long (0: no limit)
  // registration pair: the files (or a --request), as `register pair` names them
  std::string source, target, init, max_corr, reg_method = "gicp";
  int max_iterations = 0, threads = 0;
  double voxel = 0;
  bool global = false;
};

// Prints "gtbench: message" and returns kExitUsage.
int Usage(std::string_view message);

std::string BenchmarkNameOf(const std::string& id);    // "demo" -> "benchmarks/demo"
std::string SubmissionNameOf(const std::string& id);   // "2" -> "submissions/2"
std::string TokenNameOf(const std::string& id);       // "7" -> "tokens/7"
std::string OperationNameOf(const std::string& id);  // "3" -> "operations/3"
std::string DatasetNameOf(const std::string& id);     // "hall" -> "datasets/hall"
std::string SequenceNameOf(const std::string& benchmark, const std::string& id);
std::string StreamNameOf(const std::string& dataset, const std::string& id);
std::string_view LastPathSegment(std::string_view name);  // "a/b/c" -> "c"

// "tum", "kitti", "euroc", "auto" (detect); nullopt for anything else.
std::optional<v1::TrajectoryFormat> ParseFormatFlag(std::string_view name);

// Reads a whole file; nullopt when it cannot be read.
std::optional<std::string> Slurp(const std::string& path);

// 32 lowercase hex digits from the system's random source.
std::string RandomIdempotencyKey();

// `text` with control characters, bidi overrides and isolates escaped
// (\x1b, \u202e): method names, descriptions, submitters and failure reasons
// come from other users and must not rewrite the terminal.
std::string Shown(std::string_view text);

// The table `leaderboard` prints, with every user's text Shown().
std::string LeaderboardTable(const v1::Leaderboard& board);

// The commands, one function each (benchmark_commands.cc and the like).
int BenchmarkCreate(const Flags& f);
int BenchmarkList(const Flags& f);
int BenchmarkGet(const Flags& f);
int BenchmarkSetOpen(const Flags& f, bool open);
int SequenceUpload(const Flags& f, bool replace);
int SequenceList(const Flags& f);
int Submit(const Flags& f);
int SubmissionGet(const Flags& f);
int SubmissionWatch(const Flags& f);
int SubmissionList(const Flags& f);
int LeaderboardShow(const Flags& f);
int TokenCreate(const Flags& f);
int TokenList(const Flags& f);
int TokenRevoke(const Flags& f);
int TokenWhoami(const Flags& f);
int DatasetCreate(const Flags& f);
int DatasetList(const Flags& f);
int DatasetGet(const Flags& f);
int StreamCreate(const Flags& f);
int StreamList(const Flags& f);
int AcquisitionsList(const Flags& f);
int CloudExport(const Flags& f);
int FusionStart(const Flags& f);
int RegistrationStart(const Flags& f);
int RegistrationPair(const Flags& f);
int OperationGet(const Flags& f);
int OperationList(const Flags& f);
int OperationWait(const Flags& f);
int OperationCancel(const Flags& f);
int ImportScans(const Flags& f);
int ImportTrajectory(const Flags& f);
int ImportRawseeds(const Flags& f);
int ImportRosbag2(const Flags& f);

}  // namespace gtbench::cli
