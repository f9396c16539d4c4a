// fusion start, registration start and operation get|list|wait|cancel:
// the services that start operations, and OperationsService, from the
// command line.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <thread>

#include <google/protobuf/util/json_util.h>

#include "services/cli/exit_codes.h"
#include "services/cli/json_output.h"
#include "services/cli/remote_common.h"

namespace gtbench::cli {
namespace {

// The operation with its request and response unpacked (fusion's report as
// an object), not as Any bytes.
nlohmann::json OperationJson(const v1::Operation& op) {
  v1::Operation plain = op;
  plain.clear_request();
  plain.clear_response();
  nlohmann::json out = MessageToJson(plain);
  out["state"] = EnumValueName(*v1::OperationState_descriptor()->FindValueByNumber(op.state()));
  v1::FusionRequest fusion_request;
  v1::SequenceRegistrationRequest registration_request;
  if (op.request().UnpackTo(&fusion_request)) out["request"] = MessageToJson(fusion_request);
  if (op.request().UnpackTo(&registration_request)) {
    out["request"] = MessageToJson(registration_request);
  }
  v1::FusionResult result;
  v1::SequenceRegistrationResult registered;
  if (op.has_response() && op.response().UnpackTo(&result)) {
    nlohmann::json response = MessageToJson(result);
    response.erase("report_json");
    response["report"] = nlohmann::json::parse(result.report_json(), nullptr, false);
    out["response"] = std::move(response);
  } else if (op.has_response() && op.response().UnpackTo(&registered)) {
    out["response"] = MessageToJson(registered);
  }
  return out;
}

void PrintOperation(const v1::Operation& op) {
  const auto* state = v1::OperationState_descriptor()->FindValueByNumber(op.state());
  std::printf("%s  %s  %s  %.0f%%  %s\n", Shown(op.name()).c_str(), Shown(op.kind()).c_str(),
              state ? EnumValueName(*state).c_str() : "?", 100 * op.progress(),
              Shown(op.stage()).c_str());
  if (op.has_error()) std::printf("  error: %s\n", Shown(op.error().message()).c_str());
  v1::FusionResult result;
  if (op.has_response() && op.response().UnpackTo(&result)) {
    std::printf("  %lld poses", static_cast<long long>(result.poses()));
    if (!result.sequence().empty()) {
      std::printf(", %s ground truth v%lld%s", Shown(result.sequence()).c_str(),
                  static_cast<long long>(result.ground_truth_version()),
                  result.already_published() ? " (already published)" : "");
    }
    std::printf("\n");
    for (const auto& s : result.sources()) {
      std::printf("  %s  %s  rows %lld  used %lld  gated %lld\n", Shown(s.stream()).c_str(),
                  Shown(s.kind()).c_str(), static_cast<long long>(s.rows()),
                  static_cast<long long>(s.rows_used()), static_cast<long long>(s.rows_gated()));
    }
  }
  v1::SequenceRegistrationResult registered;
  if (op.has_response() && op.response().UnpackTo(&registered)) {
    std::printf("  %d scans -> %s%s", registered.scans_size(),
                Shown(registered.pose_stream()).c_str(),
                registered.already_published() ? " (already published)" : "");
    if (!registered.map_stream().empty()) {
      std::printf(", map %s (%llu points)", Shown(registered.map_stream()).c_str(),
                  static_cast<unsigned long long>(registered.map_points()));
    }
    std::printf("\n");
    for (const auto& p : registered.pairs()) {
      std::printf("  %d <- %d  fitness %.3f  rmse %.4f m  residual %.4f -> %.4f m%s\n", p.i(),
                  p.j(), p.fitness(), p.inlier_rmse(), p.residual_sequential_m(),
                  p.residual_optimized_m(), p.used() ? "" : "  (not used)");
    }
  }
}

// Waiting callers (scripts, CI) learn a failed or cancelled outcome from the
// exit code (3); `get` and `cancel` only report.
int Show(const Flags& f, const v1::Operation& op, bool waited) {
  if (f.json) PrintJson(OperationJson(op), std::cout);
  else PrintOperation(op);
  const bool failed =
      op.state() == v1::OPERATION_STATE_FAILED || op.state() == v1::OPERATION_STATE_CANCELLED;
  return waited && failed ? kExitBadInput : kExitOk;
}

// Until done, or `limit_s` (0: no limit) passed: WaitOperation in steps the
// server allows.
grpc::Status WaitUntilDone(Client& client, const std::string& name, double limit_s,
                           v1::Operation* op) {
  const auto start = std::chrono::steady_clock::now();
  while (true) {
    v1::WaitOperationRequest request;
    request.set_name(name);
    request.set_timeout_ms(30'000);
    if (limit_s > 0) {
      const double left = limit_s - std::chrono::duration<double>(
                                        std::chrono::steady_clock::now() - start).count();
      if (left <= 0) return grpc::Status::OK;
      request.set_timeout_ms(std::max<int64_t>(1, static_cast<int64_t>(left * 1000)));
    }
    auto status = client.operations().WaitOperation(client.Context().get(), request, op);
    if (!status.ok() || op->done()) return status;
  }
}

// A start call whose request comes from a JSON file: parse, call, and with
// --wait follow the operation to its end.
template <typename Start, typename Call>
int StartOperation(const Flags& f, std::string_view what, Call call) {
  auto text = Slurp(f.request_file);
  if (!text) return Usage("--request: cannot read " + f.request_file);
  Start request;
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  auto parsed = google::protobuf::util::JsonStringToMessage(*text, request.mutable_request(), options);
  if (!parsed.ok()) {
    std::cerr << "gtbench: " << f.request_file << ": not a " << what << ": "
              << Shown(std::string(parsed.message())) << "\n";
    return kExitBadInput;
  }
  request.set_request_id(f.request_id);
  int error = 0;
  auto client = Client::Connect(f.connection, &error);
  if (!client) return error;
  v1::Operation op;
  auto status = call(*client, request, &op);
  if (!status.ok()) return ReportRpcError(status);
  if (f.wait && !op.done()) {
    status = WaitUntilDone(*client, op.name(), 0, &op);
    if (!status.ok()) return ReportRpcError(status);
  }
  return Show(f, op, f.wait);
}

}  // namespace

int FusionStart(const Flags& f) {
  return StartOperation<v1::StartFusionRequest>(
      f, "FusionRequest", [](Client& client, const v1::StartFusionRequest& r, v1::Operation* op) {
        return client.fusion().StartFusion(client.Context().get(), r, op);
      });
}

int RegistrationStart(const Flags& f) {
  return StartOperation<v1::StartSequenceRegistrationRequest>(
      f, "SequenceRegistrationRequest",
      [](Client& client, const v1::StartSequenceRegistrationRequest& r, v1::Operation* op) {
        return client.registration().StartSequenceRegistration(client.Context().get(), r, op);
      });
}

int OperationGet(const Flags& f) {
  int error = 0;
  auto client = Client::Connect(f.connection, &error);
  if (!client) return error;
  v1::GetOperationRequest request;
  request.set_name(OperationNameOf(f.id));
  v1::Operation op;
  auto status = client->operations().GetOperation(client->Context().get(), request, &op);
  if (!status.ok()) return ReportRpcError(status);
  return Show(f, op, false);
}

int OperationList(const Flags& f) {
  if (f.page_size < 0) return Usage("--page-size must be >= 0");
  int error = 0;
  auto client = Client::Connect(f.connection, &error);
  if (!client) return error;
  v1::ListOperationsRequest request;
  request.set_kind(f.kind);
  request.set_page_size(f.page_size);
  nlohmann::json all = nlohmann::json::array();
  while (true) {
    v1::ListOperationsResponse page;
    auto status = client->operations().ListOperations(client->Context().get(), request, &page);
    if (!status.ok()) return ReportRpcError(status);
    for (const auto& op : page.operations()) {
      if (f.json) all.push_back(OperationJson(op));
      else PrintOperation(op);
    }
    if (page.next_page_token().empty()) break;
    request.set_page_token(page.next_page_token());
  }
  if (f.json) PrintJson(nlohmann::json{{"operations", all}}, std::cout);
  return kExitOk;
}

int OperationWait(const Flags& f) {
  int error = 0;
  auto client = Client::Connect(f.connection, &error);
  if (!client) return error;
  v1::Operation op;
  auto status = WaitUntilDone(*client, OperationNameOf(f.id), f.wait_s, &op);
  if (!status.ok()) return ReportRpcError(status);
  return Show(f, op, true);
}

int OperationCancel(const Flags& f) {
  int error = 0;
  auto client = Client::Connect(f.connection, &error);
  if (!client) return error;
  v1::CancelOperationRequest request;
  request.set_name(OperationNameOf(f.id));
  v1::Operation op;
  auto status = client->operations().CancelOperation(client->Context().get(), request, &op);
  if (!status.ok()) return ReportRpcError(status);
  return Show(f, op, false);
}

}  // namespace gtbench::cli
