// registration pair: two cloud files sent inline (or a RegisterPairRequest
// naming stored scans) registered on the server, printed with the offline
// `register pair` contract's fields plus the server's.
#include <iostream>

#include <google/protobuf/util/json_util.h>

#include "common/pointcloud/cloud_payload.h"
#include "common/pointcloud/formats.h"
#include "common/text/text_fields.h"
#include "services/cli/exit_codes.h"
#include "services/cli/json_output.h"
#include "services/cli/remote_common.h"

namespace gtbench::cli {
namespace {

// A cloud file as an inline cloud; prints the reader's message on failure.
bool InlineFromFile(const std::string& path, const char* flag, v1::InlineCloud* out) {
  auto cloud = ReadPointCloudFile(path);
  if (!cloud.ok()) {
    std::cerr << "gtbench: " << flag << ": " << Shown(std::string(cloud.status().message()))
              << "\n";
    return false;
  }
  cloud->intensities.clear();
  out->set_point_count(cloud->size());
  out->set_xyz(PackCloudPayload(*cloud));
  return true;
}

}  // namespace

int RegistrationPair(const Flags& f) {
  v1::RegisterPairRequest request;
  if (!f.request_file.empty()) {
    if (!f.source.empty() || !f.target.empty()) {
      return Usage("give --request or --source/--target, not both");
    }
    auto text = Slurp(f.request_file);
    if (!text) return Usage("--request: cannot read " + f.request_file);
    google::protobuf::util::JsonParseOptions options;
    auto parsed = google::protobuf::util::JsonStringToMessage(*text, &request, options);
    if (!parsed.ok()) {
      std::cerr << "gtbench: " << f.request_file << ": not a RegisterPairRequest: "
                << Shown(std::string(parsed.message())) << "\n";
      return kExitBadInput;
    }
  } else {
    if (f.source.empty() || f.target.empty()) {
      return Usage("give --source and --target (cloud files), or --request");
    }
    v1::RegistrationSettings& s = *request.mutable_settings();
    if (f.reg_method == "icp") s.set_method(v1::REGISTRATION_METHOD_ICP);
    else if (f.reg_method == "plane") s.set_method(v1::REGISTRATION_METHOD_PLANE);
    else if (f.reg_method == "gicp") s.set_method(v1::REGISTRATION_METHOD_GICP);
    else return Usage("--method: \"" + Shown(f.reg_method) + "\" is not one of icp, plane, gicp");
    if (!f.max_corr.empty()) {
      // The server judges what the numbers mean (positive, rigid) and names the field.
      auto distances = text::ParseNumberList(f.max_corr);
      if (!distances.ok() || distances->empty()) return Usage("--max-corr: not D[,D...]");
      for (double d : *distances) s.add_max_correspondence_distance_m(d);
    }
    s.set_max_iterations(f.max_iterations);
    s.set_voxel_m(f.voxel);
    s.set_global(f.global);
    s.set_threads(f.threads);
    if (!f.init.empty()) {
      auto text = Slurp(f.init);
      if (!text) return Usage("--init: cannot read " + f.init);
      auto numbers = text::ParseNumberList(*text);
      if (!numbers.ok() || numbers->size() != 16) {
        std::cerr << "gtbench: --init: " << Shown(f.init)
                  << ": expected 16 numbers (a 4x4 matrix, row-major)\n";
        return kExitBadInput;
      }
      for (double v : *numbers) request.mutable_initial()->add_matrix(v);
    }
    if (!InlineFromFile(f.source, "--source", request.mutable_source()->mutable_inline_cloud()) ||
        !InlineFromFile(f.target, "--target", request.mutable_target()->mutable_inline_cloud())) {
      return kExitBadInput;
    }
  }
  int error = 0;
  auto client = Client::Connect(f.connection, &error);
  if (!client) return error;
  v1::PairRegistration result;
  auto status = client->registration().RegisterPair(client->Context().get(), request, &result);
  if (!status.ok()) return ReportRpcError(status);
  nlohmann::json out = MessageToJson(result);
  nlohmann::json transform = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < 4; ++c) row.push_back(result.target_from_source().matrix(4 * r + c));
    transform.push_back(row);
  }
  // The offline command's field names and types, for scripts that use both.
  out["transform"] = transform;
  out["converged"] = result.converged();
  out["iterations"] = result.iterations();
  out["fitness"] = result.fitness();
  out["inlier_rmse"] = result.inlier_rmse();
  out["seconds"] = result.seconds();
  out["source_points"] = result.source_points();
  out["target_points"] = result.target_points();
  if (f.json) {
    PrintJson(out, std::cout);
  } else {
    std::printf("%s  %d iterations  fitness %.4f  inlier rmse %.5f m  %.3f s\n",
                result.converged() ? "converged" : "NOT converged", result.iterations(),
                result.fitness(), result.inlier_rmse(), result.seconds());
    for (const auto& row : transform) {
      std::printf("  %12.8f %12.8f %12.8f %12.8f\n", row[0].get<double>(), row[1].get<double>(),
                  row[2].get<double>(), row[3].get<double>());
    }
  }
  return kExitOk;
}

}  // namespace gtbench::cli
