// gtbench-register: the offline registration commands. `gtbench register
// ...` runs this binary, so the gtbench CLI itself never loads PCL (its
// start-up stays a few ms).
//   gtbench-register pair --source FILE --target FILE [--init FILE]
//       --method icp|plane|gicp [--max-corr D[,D...]] [--max-iterations N]
//       [--voxel V] [--global] [--threads N] --json
//   gtbench-register sequence --scan FILE [--scan FILE ...] [--init FILE | --init-3dtk]
//       [--method ...] [--max-corr D[,D...]] [--voxel V] [--pair-distance D] [--out FILE] --json
//   gtbench-register cloud-stats | filter | assemble ...  (cloud_commands.h),
//       reconstruct ... (reconstruct_command.h), control-points ...
//       (control_points_command.h); `gtbench cloud-stats ...` etc. run this
//       binary with those names
// Exit codes as gtbench's: 0 ok, 2 usage, 3 an input was rejected.
#include <iostream>
#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

#include "services/registration/cloud_commands.h"
#include "services/registration/control_points_command.h"
#include "services/registration/reconstruct_command.h"
#include "services/registration/register_pair_command.h"
#include "services/registration/register_sequence_command.h"

int main(int argc, char** argv) {
  if (argc >= 2 && gtbench::registration::IsCloudCommand(argv[1])) {
    return gtbench::registration::RunCloudCommandLine(argc, argv, std::cout, std::cerr);
  }
  // argv[1] stands in for the program name, so CLI11 sees only the flags.
  if (argc >= 2 && std::string_view(argv[1]) == "reconstruct") {
    return gtbench::registration::RunReconstructCommandLine(argc - 1, argv + 1, std::cout,
                                                            std::cerr);
  }
  if (argc >= 2 && std::string_view(argv[1]) == "control-points") {
    return gtbench::registration::RunControlPointsCommandLine(argc - 1, argv + 1, std::cout,
                                                              std::cerr);
  }
  CLI::App app{"gtbench register: align point clouds offline"};
  app.require_subcommand(1);
  CLI::App* pair = app.add_subcommand("pair", "register a source cloud onto a target cloud");
  gtbench::registration::RegisterPairOptions options;
  std::string max_corr = "1.0";
  bool json = false;
  pair->add_option("--source", options.source_path, "cloud to move (PCD, PLY, CSV, VTK, .3d)")
      ->required();
  pair->add_option("--target", options.target_path, "cloud to align onto")->required();
  pair->add_option("--init", options.init_path,
                   "initial T_target_source: 16 numbers, row-major, whitespace or commas");
  pair->add_option("--method", options.method, "icp (point-to-point), plane or gicp")
      ->check(CLI::IsMember({"icp", "plane", "gicp"}))
      ->capture_default_str();
  pair->add_option("--max-corr", max_corr,
                   "maximum correspondence distance in m; a list runs in phases (2.5,1.0)")
      ->capture_default_str();
  pair->add_option("--max-iterations", options.max_iterations, "iterations per phase")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  pair->add_option("--voxel", options.voxel_m, "voxel grid leaf size in m before registering (0: none)")
      ->check(CLI::NonNegativeNumber);
  pair->add_flag("--global", options.global,
                 "find a start without an initial guess (FPFH features + RANSAC) first");
  pair->add_option("--threads", options.threads, "threads for the correspondence search")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  pair->add_flag("--json", json, "print the result as JSON (the only output form)");

  CLI::App* sequence = app.add_subcommand(
      "sequence", "register scans in order, then overlapping pairs, and optimise the pose graph");
  gtbench::registration::RegisterSequenceOptions seq;
  std::string seq_max_corr = "1.0";
  sequence->add_option("--scan", seq.scan_paths, "a scan (repeat, in order)")->required();
  sequence->add_option("--init", seq.init_path,
                       "initial poses: a TUM/KITTI/EuRoC file with one pose per scan");
  sequence->add_flag("--init-3dtk", seq.init_3dtk, "initial poses from the .pose beside each .3d scan");
  sequence->add_option("--method", seq.method, "icp (point-to-point), plane or gicp")
      ->check(CLI::IsMember({"icp", "plane", "gicp"}))
      ->capture_default_str();
  sequence->add_option("--max-corr", seq_max_corr,
                       "maximum correspondence distance in m; a list runs in phases (2.5,1.0)")
      ->capture_default_str();
  sequence->add_option("--max-iterations", seq.max_iterations, "iterations per phase")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sequence->add_option("--voxel", seq.voxel_m, "voxel grid leaf size in m (0: none)")
      ->check(CLI::NonNegativeNumber);
  sequence->add_option("--pair-distance", seq.pair_distance_m,
                       "register pairs whose scans lie within this distance (0: all pairs)")
      ->check(CLI::NonNegativeNumber);
  sequence->add_option("--min-fitness", seq.min_fitness,
                       "a consecutive pair below it fails; other pairs below it are left out")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  sequence->add_option("--threads", seq.threads, "threads for the correspondence search")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  sequence->add_option("--out", seq.out_path, "write the optimised poses here (KITTI)");
  sequence->add_flag("--json", json, "print the result as JSON (the only output form)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  const bool is_pair = pair->parsed();
  const char* name = is_pair ? "gtbench register pair" : "gtbench register sequence";
  auto schedule = gtbench::registration::ParseDistanceSchedule(is_pair ? max_corr : seq_max_corr);
  if (!schedule.ok()) {
    std::cerr << name << ": --max-corr: " << schedule.status().message() << "\n";
    return 2;
  }
  if (is_pair) {
    options.max_corr_dist_m = *schedule;
    auto report = gtbench::registration::RunRegisterPair(options);
    if (!report.ok()) {
      std::cerr << name << ": " << report.status().message() << "\n";
      return 3;
    }
    std::cout << *report << "\n";
    return 0;
  }
  seq.max_corr_dist_m = *schedule;
  auto report = gtbench::registration::RegisterSequenceFiles(seq);
  if (!report.ok()) {
    std::cerr << name << ": " << report.status().message() << "\n";
    return 3;
  }
  std::cout << gtbench::registration::RegisterSequenceReportToJson(*report) << "\n";
  return 0;
}
