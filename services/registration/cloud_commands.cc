#include "services/registration/cloud_commands.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <ostream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "common/pointcloud/formats.h"
#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"
#include "common/strings/text_safety.h"
#include "services/registration/command_line.h"
#include "services/registration/filters.h"
#include "services/registration/surface.h"

namespace gtbench::registration {
namespace {

absl::StatusOr<double> ParseFinite(std::string_view text, std::string_view flag) {
  return ParseFiniteFlag(text, flag);
}

std::vector<std::string_view> SplitCommas(std::string_view text) {
  std::vector<std::string_view> parts;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    parts.push_back(
        text.substr(start, comma == std::string_view::npos ? text.npos : comma - start));
    if (comma == std::string_view::npos) return parts;
    start = comma + 1;
  }
}

std::string LowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

absl::Status CheckOutPath(const std::string& path) {
  const std::string ext = LowerExtension(path);
  if (ext != ".ply" && ext != ".pcd") {
    return absl::InvalidArgumentError(
        StrCat("--out ", QuoteForMessage(path), ": unknown extension (write .ply or .pcd)"));
  }
  return absl::OkStatus();
}

absl::Status WriteCloud(const PointCloud& cloud, const std::string& path) {
  if (LowerExtension(path) == ".pcd") return WritePcdBinary(cloud, path);
  return WritePlyBinary(cloud, path);
}

nlohmann::json Vector3Json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json StatsJson(const CloudStats& stats, const EntropyFrame& frame) {
  nlohmann::json out;
  out["points"] = stats.points;
  out["bbox_min"] = Vector3Json(stats.min);
  out["bbox_max"] = Vector3Json(stats.max);
  out["voxel_m"] = frame.voxel_m;
  out["shannon_entropy_bits"] = stats.voxel_entropy_bits;
  out["bins"] = frame.bins;
  out["axis_entropy_bits"] = Vector3Json(stats.axis_entropy_bits);
  out["apen_series"] = "range_profile";
  out["apen_m"] = frame.m;
  out["apen_r"] = frame.r;
  out["apen_series_length"] = stats.apen_series_length;
  out["apen_stride"] = stats.apen_stride;
  if (stats.approximate_entropy.has_value()) {
    out["approximate_entropy"] = *stats.approximate_entropy;
  } else {
    out["approximate_entropy"] = nullptr;
  }
  return out;
}

const char* StepName(FilterKind kind) {
  switch (kind) {
    case FilterKind::kVoxel:
      return "voxel";
    case FilterKind::kCrop:
      return "crop";
    case FilterKind::kRange:
      return "range";
    case FilterKind::kSor:
      return "sor";
    case FilterKind::kIqr:
      return "iqr";
    case FilterKind::kTau:
      return "tau";
    case FilterKind::kChi2:
      return "chi2";
    case FilterKind::kMls:
      return "mls";
  }
  return "?";
}

nlohmann::json StepParamsJson(const FilterStep& step) {
  nlohmann::json params = nlohmann::json::object();
  auto bound = [](double v) -> nlohmann::json {
    if (std::isfinite(v)) return v;
    return nullptr;
  };
  switch (step.kind) {
    case FilterKind::kVoxel:
      params["voxel_m"] = step.a;
      break;
    case FilterKind::kCrop:
      params["min"] = {bound(step.box_min.x()), bound(step.box_min.y()), bound(step.box_min.z())};
      params["max"] = {bound(step.box_max.x()), bound(step.box_max.y()), bound(step.box_max.z())};
      break;
    case FilterKind::kRange:
      params["min_m"] = step.a;
      params["max_m"] = bound(step.b);
      break;
    case FilterKind::kSor:
      params["k"] = step.k;
      params["stddev_mul"] = step.b;
      break;
    case FilterKind::kIqr:
      params["k"] = step.a;
      break;
    case FilterKind::kTau:
      params["alpha"] = step.a;
      break;
    case FilterKind::kChi2:
      params["probability"] = step.a;
      break;
    case FilterKind::kMls:
      params["radius_m"] = step.a;
      params["order"] = step.k;
      break;
  }
  return params;
}

PointCloud CropBox(const PointCloud& cloud, const Eigen::Vector3d& min,
                   const Eigen::Vector3d& max) {
  std::vector<size_t> keep;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d& p = cloud.points[i];
    if ((p.array() >= min.array()).all() && (p.array() <= max.array()).all()) keep.push_back(i);
  }
  return SelectPoints(cloud, keep);
}

MlsOptions MlsStepOptions(const FilterStep& step) {
  MlsOptions options;
  options.search_radius_m = step.a;
  options.polynomial_order = step.k;
  return options;
}

absl::StatusOr<PointCloud> ApplyStep(const PointCloud& cloud, const FilterStep& step,
                                     FilterAxes axes) {
  switch (step.kind) {
    case FilterKind::kVoxel:
      return VoxelGridDownsample(cloud, step.a);
    case FilterKind::kCrop:
      return CropBox(cloud, step.box_min, step.box_max);
    case FilterKind::kRange:
      return CropRange(cloud, step.a, step.b);
    case FilterKind::kSor:
      return RemoveStatisticalOutliers(cloud, step.k, step.b);
    case FilterKind::kIqr: {
      GTB_ASSIGN_OR_RETURN(const std::vector<size_t> keep,
                           InterquartileFilter(cloud, step.a, axes));
      return SelectPoints(cloud, keep);
    }
    case FilterKind::kTau: {
      GTB_ASSIGN_OR_RETURN(const std::vector<size_t> keep, ThompsonTauFilter(cloud, step.a, axes));
      return SelectPoints(cloud, keep);
    }
    case FilterKind::kChi2: {
      GTB_ASSIGN_OR_RETURN(const std::vector<size_t> keep, ChiSquareFilter(cloud, step.a, axes));
      return SelectPoints(cloud, keep);
    }
    case FilterKind::kMls:
      return SmoothMls(cloud, MlsStepOptions(step));
  }
  return absl::InternalError("unknown filter step");
}

absl::Status CheckStep(const FilterStep& step) {
  switch (step.kind) {
    case FilterKind::kVoxel:
      if (!(step.a > 0) || !std::isfinite(step.a)) {
        return absl::InvalidArgumentError(
            StrCat("--voxel must be a positive number, got ", step.a));
      }
      return absl::OkStatus();
    case FilterKind::kCrop:
      if (step.box_min.hasNaN() || step.box_max.hasNaN()) {
        return absl::InvalidArgumentError("--crop-min/--crop-max: NaN coordinate");
      }
      for (int a = 0; a < 3; ++a) {
        if (step.box_min[a] > step.box_max[a]) {
          return absl::InvalidArgumentError(StrCat("--crop-min exceeds --crop-max on axis ",
                                                   "xyz"[a], ": ", step.box_min[a], " > ",
                                                   step.box_max[a]));
        }
      }
      return absl::OkStatus();
    case FilterKind::kRange:
      if (!(step.a >= 0) || !std::isfinite(step.a)) {
        return absl::InvalidArgumentError(StrCat("--range-min must be >= 0, got ", step.a));
      }
      if (!(step.b >= step.a)) {
        return absl::InvalidArgumentError(
            StrCat("--range-max ", step.b, " is below --range-min ", step.a));
      }
      return absl::OkStatus();
    case FilterKind::kSor:
      if (step.k < 1)
        return absl::InvalidArgumentError(StrCat("--sor: K must be >= 1, got ", step.k));
      if (!(step.b >= 0) || !std::isfinite(step.b)) {
        return absl::InvalidArgumentError(StrCat("--sor: STDDEV must be >= 0, got ", step.b));
      }
      return absl::OkStatus();
    case FilterKind::kIqr:
      if (!(step.a >= 0) || !std::isfinite(step.a)) {
        return absl::InvalidArgumentError(StrCat("--iqr must be >= 0, got ", step.a));
      }
      return absl::OkStatus();
    case FilterKind::kTau:
    case FilterKind::kChi2:
      if (!(step.a > 0 && step.a < 1)) {
        return absl::InvalidArgumentError(StrCat(step.kind == FilterKind::kTau ? "--tau" : "--chi2",
                                                 " must be in (0, 1), got ", step.a));
      }
      return absl::OkStatus();
    case FilterKind::kMls:
      if (!(step.a > 0) || !std::isfinite(step.a)) {
        return absl::InvalidArgumentError(
            StrCat("--mls must be a positive radius in m, got ", step.a));
      }
      if (step.k < 0 || step.k > 5) {
        return absl::InvalidArgumentError(StrCat("--mls-order must be in [0, 5], got ", step.k));
      }
      return ValidateMlsOptions(MlsStepOptions(step));
  }
  return absl::InternalError("unknown filter step");
}

}  // namespace

absl::StatusOr<Eigen::Vector3d> ParseVector3(std::string_view text, std::string_view flag) {
  const std::vector<std::string_view> parts = SplitCommas(text);
  if (parts.size() != 3) {
    return absl::InvalidArgumentError(StrCat(flag, ": ", QuoteForMessage(text),
                                             ": expected x,y,z (3 numbers), found ", parts.size()));
  }
  Eigen::Vector3d v;
  for (int a = 0; a < 3; ++a) {
    GTB_ASSIGN_OR_RETURN(v[a], ParseFinite(parts[static_cast<size_t>(a)], flag));
  }
  return v;
}

absl::Status ValidateCloudStatsOptions(const CloudStatsOptions& options) {
  if (options.cloud_path.empty()) return absl::InvalidArgumentError("--cloud is required");
  return ResolveEntropyFrame(PointCloud{}, options.entropy).status();
}

absl::Status ValidateFilterOptions(const FilterCommandOptions& options) {
  if (options.cloud_path.empty()) return absl::InvalidArgumentError("--cloud is required");
  GTB_RETURN_IF_ERROR(CheckOutPath(options.out_path));
  for (const FilterStep& step : options.steps) GTB_RETURN_IF_ERROR(CheckStep(step));
  return ResolveEntropyFrame(PointCloud{}, options.entropy).status();
}

absl::Status ValidateAssembleOptions(const AssembleOptions& options) {
  if (options.faces.empty()) return absl::InvalidArgumentError("at least one --face is required");
  for (const FaceSpec& face : options.faces) {
    if (face.path.empty() || !std::isfinite(face.angle_deg)) {
      return absl::InvalidArgumentError(
          StrCat("--face ", QuoteForMessage(face.path), ": needs a file and a finite angle"));
    }
  }
  if (!options.table_center_scanner.allFinite()) {
    return absl::InvalidArgumentError("--table-center is not finite");
  }
  if (!(options.voxel_m >= 0) || !std::isfinite(options.voxel_m)) {
    return absl::InvalidArgumentError(StrCat("--voxel must be >= 0, got ", options.voxel_m));
  }
  if (!options.out_path.empty()) GTB_RETURN_IF_ERROR(CheckOutPath(options.out_path));
  return absl::OkStatus();
}

absl::StatusOr<std::string> RunCloudStats(const CloudStatsOptions& options) {
  GTB_RETURN_IF_ERROR(ValidateCloudStatsOptions(options));
  GTB_ASSIGN_OR_RETURN(const PointCloud cloud, ReadPointCloudFile(options.cloud_path));
  GTB_ASSIGN_OR_RETURN(const EntropyFrame frame, ResolveEntropyFrame(cloud, options.entropy));
  GTB_ASSIGN_OR_RETURN(const CloudStats stats, ComputeCloudStats(cloud, frame));
  nlohmann::json out = StatsJson(stats, frame);
  out["cloud"] = options.cloud_path;
  return out.dump();
}

absl::StatusOr<std::string> RunFilter(const FilterCommandOptions& options) {
  GTB_RETURN_IF_ERROR(ValidateFilterOptions(options));
  GTB_ASSIGN_OR_RETURN(PointCloud cloud, ReadPointCloudFile(options.cloud_path));
  // One grid, one set of bins and one r for both, fixed on the input, so the
  // two entropies are comparable.
  GTB_ASSIGN_OR_RETURN(const EntropyFrame frame, ResolveEntropyFrame(cloud, options.entropy));
  GTB_ASSIGN_OR_RETURN(const CloudStats before, ComputeCloudStats(cloud, frame));
  nlohmann::json steps = nlohmann::json::array();
  for (size_t i = 0; i < options.steps.size(); ++i) {
    const FilterStep& step = options.steps[i];
    const size_t points_before = cloud.size();
    absl::StatusOr<PointCloud> filtered = ApplyStep(cloud, step, options.axes);
    if (!filtered.ok()) {
      return absl::InvalidArgumentError(StrCat(options.cloud_path, ": step ", i + 1, " (",
                                               StepName(step.kind), ", ", points_before,
                                               " points): ", filtered.status().message()));
    }
    cloud = *std::move(filtered);
    nlohmann::json entry;
    entry["filter"] = StepName(step.kind);
    entry["params"] = StepParamsJson(step);
    entry["points_before"] = points_before;
    entry["points_after"] = cloud.size();
    steps.push_back(entry);
  }
  GTB_ASSIGN_OR_RETURN(const CloudStats after, ComputeCloudStats(cloud, frame));
  GTB_RETURN_IF_ERROR(WriteCloud(cloud, options.out_path));
  nlohmann::json out;
  out["cloud"] = options.cloud_path;
  out["out"] = options.out_path;
  out["input_points"] = before.points;
  out["output_points"] = after.points;
  out["per_axis"] = options.axes == FilterAxes::kPerAxis;
  out["steps"] = steps;
  out["entropy_before"] = StatsJson(before, frame);
  out["entropy_after"] = StatsJson(after, frame);
  return out.dump();
}

absl::StatusOr<std::string> RunAssemble(const AssembleOptions& options) {
  GTB_RETURN_IF_ERROR(ValidateAssembleOptions(options));
  std::vector<TableFace> faces;
  nlohmann::json faces_json = nlohmann::json::array();
  for (const FaceSpec& spec : options.faces) {
    TableFace face;
    GTB_ASSIGN_OR_RETURN(face.cloud_scanner, ReadPointCloudFile(spec.path));
    face.angle_deg = spec.angle_deg;
    faces_json.push_back({{"file", spec.path},
                          {"angle_deg", spec.angle_deg},
                          {"points", face.cloud_scanner.size()}});
    faces.push_back(std::move(face));
  }
  GTB_ASSIGN_OR_RETURN(PointCloud assembled,
                       AssembleTableFaces(faces, options.table_center_scanner));
  const size_t merged_points = assembled.size();
  if (options.voxel_m > 0) {
    GTB_ASSIGN_OR_RETURN(assembled, VoxelGridDownsample(assembled, options.voxel_m));
  }
  if (!options.out_path.empty()) GTB_RETURN_IF_ERROR(WriteCloud(assembled, options.out_path));
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  if (!assembled.empty()) {
    min = max = assembled.points[0];
    for (const Eigen::Vector3d& p : assembled.points) {
      min = min.cwiseMin(p);
      max = max.cwiseMax(p);
    }
  }
  nlohmann::json out;
  out["faces"] = faces_json;
  out["table_center"] = Vector3Json(options.table_center_scanner);
  out["merged_points"] = merged_points;
  out["voxel_m"] = options.voxel_m;
  out["points"] = assembled.size();
  out["bbox_min"] = Vector3Json(min);
  out["bbox_max"] = Vector3Json(max);
  if (options.out_path.empty()) {
    out["out"] = nullptr;
  } else {
    out["out"] = options.out_path;
  }
  return out.dump();
}

bool IsCloudCommand(std::string_view name) {
  return name == "cloud-stats" || name == "filter" || name == "assemble";
}

namespace {

template <typename Options>
int Finish(std::string_view command, const Options& options,
           absl::Status (*validate)(const Options&),
           absl::StatusOr<std::string> (*run)(const Options&), std::ostream& out,
           std::ostream& err) {
  return RunValidated(command, options, validate, run, out, err);
}

int CloudStatsCommandLine(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  CLI::App app{"gtbench cloud-stats: point count, bounding box and entropies of a cloud",
               "gtbench cloud-stats"};
  CloudStatsOptions options;
  std::string voxel = "0";
  std::string r = "0";
  bool json = false;
  app.add_option("--cloud", options.cloud_path, "cloud (PCD, PLY, CSV, VTK, .3d)")->required();
  app.add_option("--voxel", voxel,
                 "occupancy-grid edge in m for the Shannon entropy (0: longest box edge / bins)");
  app.add_option("--bins", options.entropy.bins, "per-axis histogram bins")->capture_default_str();
  app.add_option("--m", options.entropy.m, "ApEn embedding dimension")->capture_default_str();
  app.add_option("--r", r, "ApEn tolerance in m (0: 0.2 x the range profile's SD)");
  app.add_flag("--json", json, "print the result as JSON (the only output form)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ParseFailure(app, e, out, err);
  }
  absl::StatusOr<double> voxel_m = ParseFinite(voxel, "--voxel");
  absl::StatusOr<double> r_m = ParseFinite(r, "--r");
  for (const absl::Status& s : {voxel_m.status(), r_m.status()}) {
    if (!s.ok()) {
      err << "gtbench cloud-stats: " << s.message() << "\n";
      return kExitUsage;
    }
  }
  options.entropy.voxel_m = *voxel_m;
  options.entropy.r = *r_m;
  return Finish<CloudStatsOptions>("cloud-stats", options, &ValidateCloudStatsOptions,
                                   &RunCloudStats, out, err);
}

int FilterCommandLine(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  CLI::App app{"gtbench filter: apply filters in the order given and write the result",
               "gtbench filter"};
  FilterCommandOptions options;
  std::string voxel, crop_min, crop_max, range_min, range_max, sor, iqr, tau, chi2, mls;
  std::string mls_order = "2";
  bool per_axis = false;
  bool json = false;
  app.add_option("--cloud", options.cloud_path, "cloud to filter (PCD, PLY, CSV, VTK, .3d)")
      ->required();
  app.add_option("--out", options.out_path, "where to write the result (.ply or .pcd)")->required();
  CLI::Option* voxel_opt = app.add_option("--voxel", voxel, "voxel grid, leaf size in m");
  CLI::Option* crop_min_opt =
      app.add_option("--crop-min", crop_min, "box crop, lower corner x,y,z");
  CLI::Option* crop_max_opt =
      app.add_option("--crop-max", crop_max, "box crop, upper corner x,y,z");
  CLI::Option* range_min_opt = app.add_option("--range-min", range_min, "range crop, minimum in m");
  CLI::Option* range_max_opt = app.add_option("--range-max", range_max, "range crop, maximum in m");
  CLI::Option* sor_opt =
      app.add_option("--sor", sor, "statistical outlier removal K,STDDEV (PCL's rule)");
  CLI::Option* iqr_opt =
      app.add_option("--iqr", iqr, "interquartile fences, factor K (1.5: Tukey)");
  CLI::Option* tau_opt =
      app.add_option("--tau", tau, "modified Thompson tau at significance ALPHA");
  CLI::Option* chi2_opt =
      app.add_option("--chi2", chi2, "chi-square cut on the Mahalanobis distance, probability P");
  CLI::Option* mls_opt =
      app.add_option("--mls", mls, "Moving Least Squares smoothing, search radius in m");
  CLI::Option* mls_order_opt =
      app.add_option("--mls-order", mls_order, "polynomial order of --mls, 0..5")
          ->capture_default_str();
  app.add_flag("--per-axis", per_axis, "iqr, tau and chi2 per axis (default: jointly)");
  app.add_flag("--json", json, "print the result as JSON (the only output form)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ParseFailure(app, e, out, err);
  }
  auto usage = [&](const absl::Status& s) {
    err << "gtbench filter: " << s.message() << "\n";
    return kExitUsage;
  };
  // The crop (and range) bounds are one step, placed where the first of its
  // two flags appears.
  bool crop_added = false;
  bool range_added = false;
  for (const CLI::Option* opt : app.parse_order()) {
    FilterStep step;
    if (opt == voxel_opt) {
      step.kind = FilterKind::kVoxel;
      absl::StatusOr<double> v = ParseFinite(voxel, "--voxel");
      if (!v.ok()) return usage(v.status());
      step.a = *v;
    } else if (opt == crop_min_opt || opt == crop_max_opt) {
      if (crop_added) continue;
      crop_added = true;
      step.kind = FilterKind::kCrop;
      if (!crop_min.empty()) {
        absl::StatusOr<Eigen::Vector3d> v = ParseVector3(crop_min, "--crop-min");
        if (!v.ok()) return usage(v.status());
        step.box_min = *v;
      }
      if (!crop_max.empty()) {
        absl::StatusOr<Eigen::Vector3d> v = ParseVector3(crop_max, "--crop-max");
        if (!v.ok()) return usage(v.status());
        step.box_max = *v;
      }
    } else if (opt == range_min_opt || opt == range_max_opt) {
      if (range_added) continue;
      range_added = true;
      step.kind = FilterKind::kRange;
      step.a = 0;
      step.b = INFINITY;
      if (!range_min.empty()) {
        absl::StatusOr<double> v = ParseFinite(range_min, "--range-min");
        if (!v.ok()) return usage(v.status());
        step.a = *v;
      }
      if (!range_max.empty()) {
        absl::StatusOr<double> v = ParseFinite(range_max, "--range-max");
        if (!v.ok()) return usage(v.status());
        step.b = *v;
      }
    } else if (opt == sor_opt) {
      step.kind = FilterKind::kSor;
      const std::vector<std::string_view> parts = SplitCommas(sor);
      if (parts.size() != 2) {
        return usage(absl::InvalidArgumentError(
            StrCat("--sor ", QuoteForMessage(sor), ": expected K,STDDEV")));
      }
      absl::StatusOr<double> k = ParseFinite(parts[0], "--sor K");
      if (!k.ok()) return usage(k.status());
      if (*k != std::floor(*k) || *k < 1 || *k > 1e6) {
        return usage(absl::InvalidArgumentError(
            StrCat("--sor: K must be a whole number in [1, 1000000], got ", *k)));
      }
      step.k = static_cast<int>(*k);
      absl::StatusOr<double> stddev = ParseFinite(parts[1], "--sor STDDEV");
      if (!stddev.ok()) return usage(stddev.status());
      step.b = *stddev;
    } else if (opt == iqr_opt || opt == tau_opt || opt == chi2_opt) {
      const std::string& text = opt == iqr_opt ? iqr : opt == tau_opt ? tau : chi2;
      step.kind = opt == iqr_opt   ? FilterKind::kIqr
                  : opt == tau_opt ? FilterKind::kTau
                                   : FilterKind::kChi2;
      absl::StatusOr<double> v = ParseFinite(text, opt->get_name());
      if (!v.ok()) return usage(v.status());
      step.a = *v;
    } else if (opt == mls_opt) {
      step.kind = FilterKind::kMls;
      absl::StatusOr<double> radius = ParseFinite(mls, "--mls");
      if (!radius.ok()) return usage(radius.status());
      absl::StatusOr<double> order = ParseFinite(mls_order, "--mls-order");
      if (!order.ok()) return usage(order.status());
      if (*order != std::floor(*order) || *order < 0 || *order > 5) {
        return usage(absl::InvalidArgumentError(
            StrCat("--mls-order must be a whole number in [0, 5], got ", *order)));
      }
      step.a = *radius;
      step.k = static_cast<int>(*order);
    } else {
      continue;
    }
    options.steps.push_back(step);
  }
  if (mls_order_opt->count() > 0 && mls_opt->count() == 0) {
    return usage(absl::InvalidArgumentError("--mls-order needs --mls"));
  }
  options.axes = per_axis ? FilterAxes::kPerAxis : FilterAxes::kJoint;
  return Finish<FilterCommandOptions>("filter", options, &ValidateFilterOptions, &RunFilter, out,
                                      err);
}

int AssembleCommandLine(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  CLI::App app{"gtbench assemble: merge rotating-table faces into one cloud", "gtbench assemble"};
  AssembleOptions options;
  std::vector<std::string> faces;
  std::string center;
  std::string voxel = "0";
  bool json = false;
  app.add_option("--face", faces, "FILE:ANGLE_DEG, the table angle (ccw about +z) of that scan")
      ->required();
  app.add_option("--table-center", center, "the table axis' point x,y,z in the scanner frame")
      ->required();
  app.add_option("--voxel", voxel, "voxel grid leaf size in m on the merged cloud (0: none)");
  app.add_option("--out", options.out_path, "where to write the merged cloud (.ply or .pcd)");
  app.add_flag("--json", json, "print the result as JSON (the only output form)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ParseFailure(app, e, out, err);
  }
  auto usage = [&](const absl::Status& s) {
    err << "gtbench assemble: " << s.message() << "\n";
    return kExitUsage;
  };
  for (const std::string& text : faces) {
    absl::StatusOr<FaceSpec> spec = ParseFaceSpec(text);
    if (!spec.ok()) return usage(spec.status());
    options.faces.push_back(*spec);
  }
  absl::StatusOr<Eigen::Vector3d> c = ParseVector3(center, "--table-center");
  if (!c.ok()) return usage(c.status());
  options.table_center_scanner = *c;
  absl::StatusOr<double> v = ParseFinite(voxel, "--voxel");
  if (!v.ok()) return usage(v.status());
  options.voxel_m = *v;
  return Finish<AssembleOptions>("assemble", options, &ValidateAssembleOptions, &RunAssemble, out,
                                 err);
}

}  // namespace

int RunCloudCommandLine(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  if (argc < 2 || !IsCloudCommand(argv[1])) {
    err << "gtbench: expected cloud-stats, filter or assemble\n";
    return kExitUsage;
  }
  const std::string_view command = argv[1];
  // argv[1] stands in for the program name, so CLI11 sees only the flags.
  if (command == "cloud-stats") return CloudStatsCommandLine(argc - 1, argv + 1, out, err);
  if (command == "filter") return FilterCommandLine(argc - 1, argv + 1, out, err);
  return AssembleCommandLine(argc - 1, argv + 1, out, err);
}

}  // namespace gtbench::registration
