#include "services/registration/reconstruct_command.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <ostream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "common/pointcloud/formats.h"
#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"
#include "services/registration/command_line.h"
#include "common/strings/text_safety.h"
#include "services/registration/cloud_commands.h"
#include "services/registration/filters.h"
#include "services/registration/triangle_mesh.h"

namespace gtbench::registration {
namespace {

absl::StatusOr<double> ParseNumber(const std::string& text, std::string_view flag) {
  return ParseFiniteFlag(text, flag);
}

absl::StatusOr<int> ParseWhole(const std::string& text, std::string_view flag) {
  GTB_ASSIGN_OR_RETURN(const double v, ParseNumber(text, flag));
  if (v != std::floor(v) || std::abs(v) > 1e9) {
    return absl::InvalidArgumentError(
        StrCat(flag, ": ", QuoteForMessage(text), " is not a whole number"));
  }
  return static_cast<int>(v);
}

// The option checks of ValidatePoissonOptions, named by their flags.
absl::Status CheckPoissonFlags(const PoissonOptions& p) {
  if (p.depth < 1 || p.depth > 12) {
    return absl::InvalidArgumentError(StrCat("--depth must be in [1, 12], got ", p.depth));
  }
  if (!(p.point_weight >= 0) || !std::isfinite(p.point_weight)) {
    return absl::InvalidArgumentError(StrCat("--point-weight must be >= 0, got ", p.point_weight));
  }
  if (!(p.samples_per_node >= 1 && p.samples_per_node <= 1000)) {
    return absl::InvalidArgumentError(
        StrCat("--samples-per-node must be in [1, 1000], got ", p.samples_per_node));
  }
  if (p.normals_k < 3 || p.normals_k > 1000) {
    return absl::InvalidArgumentError(
        StrCat("--normals-k must be in [3, 1000], got ", p.normals_k));
  }
  if (p.threads < 1 || p.threads > 256) {
    return absl::InvalidArgumentError(StrCat("--threads must be in [1, 256], got ", p.threads));
  }
  return ValidatePoissonOptions(p);
}

nlohmann::json Vector3Json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

absl::Status ValidateReconstructOptions(const ReconstructOptions& options) {
  if (options.cloud_path.empty()) return absl::InvalidArgumentError("--cloud is required");
  std::string ext = std::filesystem::path(options.out_path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext != ".ply") {
    return absl::InvalidArgumentError(
        StrCat("--out ", QuoteForMessage(options.out_path), ": the mesh is written as .ply"));
  }
  if (!(options.voxel_m >= 0) || !std::isfinite(options.voxel_m)) {
    return absl::InvalidArgumentError(StrCat("--voxel must be >= 0, got ", options.voxel_m));
  }
  return CheckPoissonFlags(options.poisson);
}

absl::StatusOr<std::string> RunReconstruct(const ReconstructOptions& options) {
  GTB_RETURN_IF_ERROR(ValidateReconstructOptions(options));
  GTB_ASSIGN_OR_RETURN(PointCloud cloud, ReadPointCloudFile(options.cloud_path));
  const size_t input_points = cloud.size();
  if (options.voxel_m > 0) {
    GTB_ASSIGN_OR_RETURN(cloud, VoxelGridDownsample(cloud, options.voxel_m));
  }
  const bool had_normals = cloud.has_normals();
  const auto start = std::chrono::steady_clock::now();
  absl::StatusOr<TriangleMesh> mesh = ReconstructPoisson(cloud, options.poisson);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!mesh.ok()) {
    return absl::Status(mesh.status().code(),
                        StrCat(options.cloud_path, ": ", mesh.status().message()));
  }
  if (mesh->faces.empty()) {
    return absl::FailedPreconditionError(
        StrCat(options.cloud_path, ": the reconstruction has no faces (", cloud.size(),
               " points; try a smaller --depth or --samples-per-node)"));
  }
  Eigen::Vector3d min = mesh->vertices[0].cast<double>();
  Eigen::Vector3d max = min;
  for (const Eigen::Vector3f& v : mesh->vertices) {
    min = min.cwiseMin(v.cast<double>());
    max = max.cwiseMax(v.cast<double>());
  }
  GTB_RETURN_IF_ERROR(WriteMeshPlyBinary(*mesh, options.out_path));
  nlohmann::json out;
  out["cloud"] = options.cloud_path;
  out["out"] = options.out_path;
  out["input_points"] = input_points;
  out["voxel_m"] = options.voxel_m;
  out["points"] = cloud.size();
  out["normals"] = had_normals ? "cloud" : "estimated";
  out["depth"] = options.poisson.depth;
  out["point_weight"] = options.poisson.point_weight;
  out["samples_per_node"] = options.poisson.samples_per_node;
  out["vertices"] = mesh->vertices.size();
  out["faces"] = mesh->faces.size();
  out["bbox_min"] = Vector3Json(min);
  out["bbox_max"] = Vector3Json(max);
  out["seconds"] = seconds;
  return out.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

int RunReconstructCommandLine(int argc, const char* const* argv, std::ostream& out,
                              std::ostream& err) {
  CLI::App app{"gtbench reconstruct: screened Poisson reconstruction of a cloud to a PLY mesh",
               "gtbench reconstruct"};
  ReconstructOptions options;
  std::string depth = "8", point_weight = "4", samples = "1", normals_k = "20", threads = "1";
  std::string viewpoint = "0,0,0", voxel = "0";
  bool json = false;
  app.add_option("--cloud", options.cloud_path, "cloud (PCD, PLY, CSV, VTK, .3d)")->required();
  app.add_option("--out", options.out_path, "where to write the mesh (.ply)")->required();
  app.add_option("--depth", depth, "octree depth 1..12")->capture_default_str();
  app.add_option("--point-weight", point_weight, "screening weight (0: unscreened)")
      ->capture_default_str();
  app.add_option("--samples-per-node", samples, "minimum points per octree leaf")
      ->capture_default_str();
  app.add_option("--normals-k", normals_k, "neighbours for normals when the cloud has none")
      ->capture_default_str();
  app.add_option("--viewpoint", viewpoint, "estimated normals point towards x,y,z (the scanner)")
      ->capture_default_str();
  app.add_option("--voxel", voxel, "voxel grid leaf size in m first (0: none)")
      ->capture_default_str();
  app.add_option("--threads", threads, "threads, 1..256")->capture_default_str();
  app.add_flag("--json", json, "print the result as JSON (the only output form)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ParseFailure(app, e, out, err);
  }
  auto usage = [&](const absl::Status& s) {
    err << "gtbench reconstruct: " << s.message() << "\n";
    return kExitUsage;
  };
  absl::StatusOr<int> d = ParseWhole(depth, "--depth");
  if (!d.ok()) return usage(d.status());
  absl::StatusOr<double> w = ParseNumber(point_weight, "--point-weight");
  if (!w.ok()) return usage(w.status());
  absl::StatusOr<double> s = ParseNumber(samples, "--samples-per-node");
  if (!s.ok()) return usage(s.status());
  absl::StatusOr<int> k = ParseWhole(normals_k, "--normals-k");
  if (!k.ok()) return usage(k.status());
  absl::StatusOr<int> t = ParseWhole(threads, "--threads");
  if (!t.ok()) return usage(t.status());
  absl::StatusOr<Eigen::Vector3d> v = ParseVector3(viewpoint, "--viewpoint");
  if (!v.ok()) return usage(v.status());
  absl::StatusOr<double> leaf = ParseNumber(voxel, "--voxel");
  if (!leaf.ok()) return usage(leaf.status());
  options.poisson.depth = *d;
  options.poisson.point_weight = *w;
  options.poisson.samples_per_node = *s;
  options.poisson.normals_k = *k;
  options.poisson.threads = *t;
  options.poisson.viewpoint = *v;
  options.voxel_m = *leaf;
  return RunValidated("reconstruct", options, ValidateReconstructOptions, RunReconstruct, out,
                      err);
}

}  // namespace gtbench::registration
