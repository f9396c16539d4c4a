#include "services/cli/remote_commands.h"

#include <iterator>
#include <memory>

#include "services/cli/remote_command_names.h"
#include "services/cli/remote_common.h"

namespace gtbench::cli {
namespace {

// What every builder below needs: the shared flags and the wiring of a
// command to its function.
struct Builder {
  std::shared_ptr<Flags> f;
  int* exit_code;
  // Every remote command takes the connection flags and --json.
  void On(CLI::App* sub, int (*run)(const Flags&), const char* json_help) const {
    AddConnectionFlags(sub, &f->connection);
    sub->add_flag("--json", f->json, json_help);
    sub->callback([f = f, exit_code = exit_code, run] { *exit_code = run(*f); });
  }
  void PageSize(CLI::App* sub) const {
    sub->add_option("--page-size", f->page_size, "rows per server call (0: the server's default)");
  }
};

constexpr const char* kRepeatedHelp =
    "keep poses whose stamp repeats the previous one, as evo does "
    "(the official TUM fr2/desk ground truth has one)";

void BuildBenchmark(CLI::App* benchmark, const Builder& b) {
  auto& f = b.f;
  benchmark->require_subcommand(1);
  CLI::App* create = benchmark->add_subcommand("create", "create a benchmark (curator)");
  create->add_option("--id", f->id, "benchmark id, [a-z][a-z0-9-]*")->required();
  create->add_option("--display-name", f->display_name, "name shown to people");
  create->add_option("--description", f->description, "what the benchmark measures");
  create->add_option("--metric", f->metrics,
                     "NAME=ape|rpe|kitti[,relation=..,align=..,delta=..,delta_unit=..,stat=..]"
                     " (repeat; default ape_trans_se3=ape,align=se3)");
  create->add_option("--primary", f->primary, "ranking metric name (default: the first)");
  create->add_option("--row-policy", f->row_policy, "best|latest: which submission of a method is ranked")
      ->check(CLI::IsMember({"best", "latest"}));
  create->add_option("--quota", f->quota, "submissions per submitter per 24 h (0: server default)");
  create->add_option("--failed-quota", f->failed_quota,
                     "failed submissions per submitter per 24 h (0: server default)");
  create->add_option("--min-hidden-pose-share", f->min_hidden_pose_share,
                     "share of a hidden sequence's GT poses a submission must cover, [0, 1] (server default 0.5)");
  create->add_option("--min-hidden-duration-share", f->min_hidden_duration_share,
                     "share of a hidden sequence's GT duration it must cover, [0, 1] (server default 0.5)");
  b.On(create, BenchmarkCreate, "print the created benchmark as JSON");
  CLI::App* list = benchmark->add_subcommand("list", "list benchmarks");
  b.PageSize(list);
  b.On(list, BenchmarkList, "print {\"benchmarks\": [...]}");
  CLI::App* get = benchmark->add_subcommand("get", "one benchmark: its metrics, quotas and rules");
  get->add_option("id", f->id, "benchmarks/{id} or {id}")->required();
  b.On(get, BenchmarkGet, "print the benchmark as JSON");
  CLI::App* close = benchmark->add_subcommand("close", "stop accepting submissions (curator)");
  close->add_option("--id", f->id, "benchmark id")->required();
  b.On(close, [](const Flags& flags) { return BenchmarkSetOpen(flags, false); },
     "print the updated benchmark as JSON");
  CLI::App* reopen = benchmark->add_subcommand("open", "accept submissions again (curator)");
  reopen->add_option("--id", f->id, "benchmark id")->required();
  b.On(reopen, [](const Flags& flags) { return BenchmarkSetOpen(flags, true); },
     "print the updated benchmark as JSON");
}

constexpr const char* kCovarianceHelp =
    "the GT's per-pose covariances, as `gtbench fuse` writes them (<out>.cov.csv); scores "
    "then carry intervals and the leaderboard marks ties";

void BuildSequence(CLI::App* sequence, const Builder& b) {
  auto& f = b.f;
  sequence->require_subcommand(1);
  CLI::App* add = sequence->add_subcommand("add", "add a sequence with its ground truth (curator)");
  add->add_option("--benchmark", f->benchmark, "benchmark id")->required();
  add->add_option("--id", f->id, "sequence id")->required();
  add->add_option("--gt", f->gt, "ground-truth file")->required()->check(CLI::ExistingFile);
  add->add_option("--format", f->format, "tum|kitti|euroc|auto")->capture_default_str();
  add->add_option("--description", f->description, "what the sequence is");
  add->add_flag("--hidden", f->hidden, "keep the ground truth and per-pose errors on the server");
  add->add_flag("--allow-repeated-stamps", f->allow_repeated_stamps, kRepeatedHelp);
  add->add_option("--covariance", f->covariance, kCovarianceHelp)->check(CLI::ExistingFile);
  b.On(add, [](const Flags& flags) { return SequenceUpload(flags, false); }, "print the sequence as JSON");
  CLI::App* replace = sequence->add_subcommand("replace-gt", "new ground-truth version; re-scores all (curator)");
  replace->add_option("--benchmark", f->benchmark, "benchmark id")->required();
  replace->add_option("--id", f->id, "sequence id")->required();
  replace->add_option("--gt", f->gt, "ground-truth file")->required()->check(CLI::ExistingFile);
  replace->add_option("--format", f->format, "tum|kitti|euroc|auto")->capture_default_str();
  replace->add_flag("--allow-repeated-stamps", f->allow_repeated_stamps, kRepeatedHelp);
  replace->add_option("--covariance", f->covariance, kCovarianceHelp)->check(CLI::ExistingFile);
  b.On(replace, [](const Flags& flags) { return SequenceUpload(flags, true); }, "print the sequence as JSON");
  CLI::App* seq_list = sequence->add_subcommand("list", "a benchmark's sequences");
  seq_list->add_option("--benchmark", f->benchmark, "benchmark id")->required();
  b.PageSize(seq_list);
  b.On(seq_list, SequenceList, "print {\"sequences\": [...]}");
}

void BuildSubmit(CLI::App* submit, const Builder& b) {
  auto& f = b.f;
  submit->add_option("--benchmark", f->benchmark, "benchmark id")->required();
  submit->add_option("--method", f->method, "method name, shown on the leaderboard")->required();
  submit->add_option("--traj", f->trajectories, "SEQUENCE=FILE (repeat per sequence)")->required();
  submit->add_option("--format", f->format, "tum|kitti|euroc|auto")->capture_default_str();
  submit->add_option("--description", f->description, "what the method is");
  submit->add_option("--paper-url", f->paper_url, "link to the paper");
  submit->add_option("--code-url", f->code_url, "link to the code");
  submit->add_option("--meta", f->metadata, "KEY=VALUE (repeat)");
  submit->add_flag("--baseline", f->baseline, "mark as a baseline (curator)");
  submit->add_flag("--wait", f->wait, "watch until scored");
  submit->add_option("--idempotency-key", f->idempotency_key,
                     "1-64 of [A-Za-z0-9_.:-]; a repeat with the same key makes no second submission "
                     "(default: a random key per invocation)");
  submit->add_option("--retries", f->retries,
                     "retries after UNAVAILABLE or DEADLINE_EXCEEDED, with the same key")
      ->capture_default_str();
  b.On(submit, Submit, "print the response (with --wait: the scored submission) as JSON");
}

void BuildSubmission(CLI::App* submission, const Builder& b) {
  auto& f = b.f;
  submission->require_subcommand(1);
  CLI::App* sget = submission->add_subcommand("get", "a submission and its scores");
  sget->add_option("name", f->name, "submissions/{id} or {id}")->required();
  sget->add_flag("--full", f->full, "with alignments and per-pose errors (public sequences)");
  b.On(sget, SubmissionGet, "print the submission as JSON");
  CLI::App* watch = submission->add_subcommand("watch", "follow a submission until it is scored");
  watch->add_option("name", f->name, "submissions/{id} or {id}")->required();
  watch->add_flag("--full", f->full, "with alignments (public sequences)");
  b.On(watch, SubmissionWatch, "print the final state as JSON");
  CLI::App* slist = submission->add_subcommand("list", "a benchmark's submissions you may see");
  slist->add_option("--benchmark", f->benchmark, "benchmark id")->required();
  b.PageSize(slist);
  b.On(slist, SubmissionList, "print {\"submissions\": [...]}");
}

void BuildLeaderboard(CLI::App* leaderboard, const Builder& b) {
  auto& f = b.f;
  leaderboard->add_option("--benchmark", f->benchmark, "benchmark id")->required();
  leaderboard->add_option("--page-size", f->page_size, "rows per page (0: the server's default, 50)");
  leaderboard->add_flag("--all", f->all, "every row, however many pages");
  b.On(leaderboard, LeaderboardShow, "print the leaderboard as JSON");
}

void BuildToken(CLI::App* token, const Builder& b) {
  auto& f = b.f;
  token->require_subcommand(1);
  CLI::App* token_create = token->add_subcommand("create", "issue a token (curator); printed once");
  token_create->add_option("--owner", f->owner, "who it is for")->required();
  token_create->add_option("--role", f->role, "submitter|curator|gateway")->capture_default_str();
  token_create->add_option("--label", f->label, "what the token is for, e.g. ci@gitlab");
  token_create->add_flag("--additional", f->additional,
                         "one more token for an existing owner (rotation: create, switch, "
                         "revoke the old one)");
  token_create->add_option("--ttl-seconds", f->ttl_seconds,
                           "expire this long after creation (0: never)")
      ->capture_default_str();
  b.On(token_create, TokenCreate, "print {\"token\", \"owner\", \"role\", \"info\"}");
  CLI::App* list = token->add_subcommand(
      "list", "tokens in force (curator: everyone's; others: their own)");
  list->add_option("--owner", f->owner, "only this owner's (curator)");
  list->add_flag("--all", f->all, "revoked and expired tokens too");
  b.PageSize(list);
  b.On(list, TokenList, "print {\"tokens\": [...]}");
  CLI::App* revoke = token->add_subcommand("revoke", "revoke a token (curator: any; others: own)");
  revoke->add_option("name", f->name, "tokens/{id} or {id}")->required();
  b.On(revoke, TokenRevoke, "print the revoked token as JSON");
  CLI::App* whoami = token->add_subcommand("whoami", "the owner, role and token of this call");
  b.On(whoami, TokenWhoami, "print {\"owner\", \"role\", \"token\"}");
}

void BuildDataset(CLI::App* dataset, const Builder& b) {
  auto& f = b.f;
  auto& d = f->data;
  dataset->require_subcommand(1);
  CLI::App* create = dataset->add_subcommand("create", "create a dataset (curator)");
  create->add_option("--id", f->id, "dataset id, [a-z0-9][a-z0-9_.-]*")->required();
  create->add_option("--title", d.title, "name shown to people");
  create->add_option("--location", d.location, "where it was recorded");
  create->add_option("--structure", d.structure, "structured|semi_structured|unstructured")
      ->capture_default_str();
  create->add_option("--setting", d.setting, "indoor|outdoor|mixed")->capture_default_str();
  create->add_option("--dynamics", d.dynamics, "static|dynamic")->capture_default_str();
  create->add_option("--lighting", d.lighting, "natural|artificial|mixed|dark")
      ->capture_default_str();
  create->add_option("--notes", d.notes, "free notes");
  create->add_flag("--hidden", f->hidden, "curators (and gateways) only: raw GT of hidden sequences");
  b.On(create, DatasetCreate, "print the dataset as JSON");
  CLI::App* list = dataset->add_subcommand("list", "datasets you may see");
  b.PageSize(list);
  b.On(list, DatasetList, "print {\"datasets\": [...]}");
  CLI::App* get = dataset->add_subcommand("get", "one dataset");
  get->add_option("id", f->id, "datasets/{id} or {id}")->required();
  b.On(get, DatasetGet, "print the dataset as JSON");
}

void BuildStream(CLI::App* stream, const Builder& b) {
  auto& f = b.f;
  auto& d = f->data;
  stream->require_subcommand(1);
  CLI::App* create = stream->add_subcommand("create", "add a stream to a dataset (curator)");
  create->add_option("--dataset", d.dataset, "dataset id")->required();
  create->add_option("--id", f->id, "stream id, [a-z0-9][a-z0-9_.-]*")->required();
  create->add_option("--kind", d.kind,
                     "point_cloud|planar_scan|prism|pose_6dof|pose_3dof|odometry|imu|gnss|"
                     "tvs_angles")
      ->required();
  create->add_option("--device", d.device, "the device, e.g. \"Leica TS15\"");
  create->add_option("--frame", d.frame, "the frame acquisitions are expressed in");
  create->add_option("--encoding", d.encoding, "point clouds: draco|lossless")
      ->capture_default_str();
  create->add_option("--bits", d.quantization_bits, "point clouds: Draco bits, 8..30 (0: 14)");
  b.On(create, StreamCreate, "print the stream as JSON");
  CLI::App* list = stream->add_subcommand("list", "a dataset's streams");
  list->add_option("--dataset", d.dataset, "dataset id")->required();
  b.PageSize(list);
  b.On(list, StreamList, "print {\"streams\": [...]}");
}

void BuildAcquisitions(CLI::App* acquisitions, const Builder& b) {
  auto& d = b.f->data;
  acquisitions->require_subcommand(1);
  CLI::App* list = acquisitions->add_subcommand("list", "a stream's acquisitions in device time order");
  list->add_option("--dataset", d.dataset, "dataset id")->required();
  list->add_option("--stream", d.stream, "stream id")->required();
  list->add_option("--from", d.from_ns, "device time, ns, inclusive");
  list->add_option("--to", d.to_ns, "device time, ns, exclusive");
  list->add_flag("--payloads", d.payloads, "with each payload (clouds: metadata only)");
  b.On(list, AcquisitionsList, "one JSON object a line");
}

void BuildCloud(CLI::App* cloud, const Builder& b) {
  auto& d = b.f->data;
  cloud->require_subcommand(1);
  CLI::App* out = cloud->add_subcommand("export", "one stored point cloud as a file");
  out->add_option("--dataset", d.dataset, "dataset id")->required();
  out->add_option("--stream", d.stream, "stream id")->required();
  out->add_option("--seq", d.seq, "sequence number")->required();
  out->add_option("--gateway", d.gateway, "whose acquisition, when several gateways used the number");
  out->add_option("--format", d.cloud_format, "pcd|ply|draco|raw")->capture_default_str();
  out->add_option("--out", d.out, "the file to write")->required();
  b.On(out, CloudExport, "print {\"out\", \"bytes\", ...}");
}

void BuildImport(CLI::App* import, const Builder& b) {
  auto& f = b.f;
  auto& d = f->data;
  import->require_subcommand(1);
  auto common = [&](CLI::App* sub, const char* what) {
    sub->add_option("path", d.path, what)->required();
    sub->add_option("--dataset", d.dataset, "dataset id")->required();
    sub->add_option("--gateway", d.gateway, "who pushes (numbers are per gateway)")
        ->default_str("import");
    sub->add_option("--device", d.device, "device of the created streams");
  };
  CLI::App* scans = import->add_subcommand("scans", "a folder or list of scans, with poses when given");
  common(scans, "folder, or a list file (cloudList.csv, pose_scanner_leica.csv)");
  scans->add_option("--layout", d.layout, "auto|pointmatcher|eth|3dtk|files")->capture_default_str();
  scans->add_option("--stream", d.stream, "cloud stream id (default scans)");
  scans->add_option("--pose-stream", d.pose_stream, "pose stream id (default scanner-pose)");
  scans->add_option("--frame", d.frame, "the clouds' frame (default scanner)");
  scans->add_option("--start-ns", d.start_ns, "device time of the first scan without stamps");
  scans->add_option("--period-ns", d.period_ns, "between scans without stamps (default 1 s)");
  scans->add_option("--stamp-unit", d.stamp_unit, "ETH pose file stamps: s|us|ns")->capture_default_str();
  scans->add_flag("--skip-non-finite", d.skip_non_finite, "drop NaN points (organized clouds)");
  b.On(scans, ImportScans, "print {\"streams\": [...]}");
  CLI::App* trajectory = import->add_subcommand("trajectory", "a TUM, KITTI or EuRoC file as a pose stream");
  common(trajectory, "trajectory file");
  trajectory->add_option("--format", f->format, "tum|kitti|euroc|auto")->capture_default_str();
  trajectory->add_option("--stream", d.stream, "stream id (default trajectory)");
  trajectory->add_option("--frame", d.frame, "the poses' frame (default world)");
  trajectory->add_option("--times", d.times, "KITTI times.txt");
  trajectory->add_option("--start-ns", d.start_ns, "device time of the first pose (KITTI)");
  trajectory->add_option("--period-ns", d.period_ns, "between poses without --times (KITTI)");
  trajectory->add_flag("--allow-repeated-stamps", f->allow_repeated_stamps, kRepeatedHelp);
  b.On(trajectory, ImportTrajectory, "print {\"streams\": [...]}");
  CLI::App* rawseeds = import->add_subcommand("rawseeds", "a RAWSEEDS ground-truth CSV");
  common(rawseeds, "SESSION-GROUNDTRUTH.csv or -GT-extended.csv");
  rawseeds->add_option("--stream", d.stream, "stream id (default ground-truth)");
  rawseeds->add_option("--frame", d.frame, "the poses' frame (default world)");
  b.On(rawseeds, ImportRawseeds, "print {\"streams\": [...]}");
  CLI::App* rosbag2 = import->add_subcommand("rosbag2", "a ROS 2 bag (.db3 or its folder)");
  common(rosbag2, "bag.db3 or the bag folder");
  rosbag2->add_option("--topic", d.topics, "only these topics (repeat)");
  b.On(rosbag2, ImportRosbag2, "print {\"streams\": [...]}");
}

void BuildFusion(CLI::App* fusion, const Builder& b) {
  auto& f = b.f;
  fusion->require_subcommand(1);
  CLI::App* start = fusion->add_subcommand(
      "start", "start fusing a dataset's streams (curator); the request is a JSON file");
  start->add_option("--request", f->request_file,
                    "gtbench.v1.FusionRequest in proto3 JSON (sources, publishTo, ...)")
      ->required()
      ->check(CLI::ExistingFile);
  start->add_option("--request-id", f->request_id,
                    "idempotency: the same id again returns the first operation");
  start->add_flag("--wait", f->wait, "wait until the operation is done; exit 3 when it failed");
  b.On(start, FusionStart, "print the operation as JSON");
}

void BuildRegistration(CLI::App* registration, const Builder& b) {
  auto& f = b.f;
  registration->require_subcommand(1);
  CLI::App* start = registration->add_subcommand(
      "start", "register a dataset's scan sequence (curator); the request is a JSON file");
  start->add_option("--request", f->request_file,
                    "gtbench.v1.SequenceRegistrationRequest in proto3 JSON (scans, poseStream, ...)")
      ->required()
      ->check(CLI::ExistingFile);
  start->add_option("--request-id", f->request_id,
                    "idempotency: the same id again returns the first operation");
  start->add_flag("--wait", f->wait, "wait until the operation is done; exit 3 when it failed");
  b.On(start, RegistrationStart, "print the operation as JSON");
  CLI::App* pair = registration->add_subcommand(
      "pair", "register --source onto --target on the server (files sent inline), or a --request");
  pair->add_option("--request", f->request_file,
                   "gtbench.v1.RegisterPairRequest in proto3 JSON (stored scans, settings)")
      ->check(CLI::ExistingFile);
  pair->add_option("--source", f->source, "cloud to move (PCD, PLY, CSV, VTK, .3d)");
  pair->add_option("--target", f->target, "cloud to align onto");
  pair->add_option("--init", f->init, "4x4 T_target_source to start from (16 numbers)");
  pair->add_option("--method", f->reg_method, "icp|plane|gicp")->capture_default_str();
  pair->add_option("--max-corr", f->max_corr, "correspondence distance(s), m: D[,D...] phases");
  pair->add_option("--max-iterations", f->max_iterations, "per phase (0: 64)");
  pair->add_option("--voxel", f->voxel, "voxel grid first, m (0: none)");
  pair->add_flag("--global", f->global, "FPFH + RANSAC first (no initial guess needed)");
  pair->add_option("--threads", f->threads, "threads (the server caps them)");
  b.On(pair, RegistrationPair, "print the result as JSON (transform, converged, fitness, ...)");
}

void BuildOperation(CLI::App* operation, const Builder& b) {
  auto& f = b.f;
  operation->require_subcommand(1);
  CLI::App* get = operation->add_subcommand("get", "one operation: state, progress, outcome");
  get->add_option("id", f->id, "operations/{id} or {id}")->required();
  b.On(get, OperationGet, "print the operation as JSON");
  CLI::App* list = operation->add_subcommand("list", "your operations (curators: all), newest first");
  list->add_option("--kind", f->kind, "only this kind (fusion, ...)");
  b.PageSize(list);
  b.On(list, OperationList, "print {\"operations\": [...]}");
  CLI::App* wait = operation->add_subcommand("wait", "wait until an operation is done");
  wait->add_option("id", f->id, "operations/{id} or {id}")->required();
  wait->add_option("--max-wait", f->wait_s, "give up after this many seconds (0: never)")
      ->check(CLI::NonNegativeNumber);
  b.On(wait, OperationWait, "print the operation as JSON");
  CLI::App* cancel = operation->add_subcommand("cancel", "ask a queued or running operation to stop");
  cancel->add_option("id", f->id, "operations/{id} or {id}")->required();
  b.On(cancel, OperationCancel, "print the operation as JSON");
}

// In kRemoteCommandNames' order.
constexpr void (*kBuilders[])(CLI::App*, const Builder&) = {
    BuildBenchmark, BuildSequence, BuildSubmit,      BuildSubmission, BuildLeaderboard,
    BuildToken,     BuildDataset,  BuildStream,      BuildAcquisitions, BuildCloud,
    BuildImport,    BuildFusion,   BuildRegistration, BuildOperation,
};
static_assert(std::size(kBuilders) == std::size(kRemoteCommandNames));

}  // namespace

void AddRemoteCommands(CLI::App& app, int* exit_code, const CommandFilter& wanted) {
  const Builder builder{std::make_shared<Flags>(), exit_code};
  for (size_t i = 0; i < std::size(kRemoteCommandNames); ++i) {
    CLI::App* sub = app.add_subcommand(kRemoteCommandNames[i].name, kRemoteCommandNames[i].help);
    if (wanted(kRemoteCommandNames[i].name)) kBuilders[i](sub, builder);
  }
}

}  // namespace gtbench::cli
