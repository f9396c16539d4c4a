// sequence add|replace-gt|list.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

#include "services/cli/exit_codes.h"
#include "services/cli/json_output.h"
#include "services/cli/remote_common.h"
#include "services/cli/stream_file.h"

namespace gtbench::cli {
namespace {

void PrintSequence(const v1::Sequence& s) {
  std::printf("%s: ground truth v%lld, %lld poses%s, %s", s.name().c_str(),
              static_cast<long long>(s.ground_truth_version()),
              static_cast<long long>(s.ground_truth_poses()),
              s.ground_truth_has_covariance() ? " with covariances" : "",
              s.hidden() ? "hidden" : "public");
  if (!s.description().empty()) std::printf(", %s", Shown(s.description()).c_str());
  std::printf("\n");
}

// StreamFile, then the covariance file (when given) as covariance_chunk
// parts after the GT's chunks, declared in the header like the GT.
template <typename Request, typename Writer>
grpc::Status StreamGroundTruth(Writer& writer, Request message, const std::string& content,
                               const std::optional<std::string>& covariance) {
  auto* h = message.mutable_header();
  h->set_size_bytes(static_cast<int64_t>(content.size()));
  h->set_sha256(Sha256Hex(content));
  if (covariance) {
    h->set_covariance_size_bytes(static_cast<int64_t>(covariance->size()));
    h->set_covariance_sha256(Sha256Hex(*covariance));
  }
  bool ok = writer->Write(message);
  for (size_t offset = 0; ok && offset < content.size(); offset += kChunkBytes) {
    message.Clear();
    message.mutable_chunk()->set_data(content.substr(offset, kChunkBytes));
    ok = writer->Write(message);
  }
  for (size_t offset = 0; ok && covariance && offset < covariance->size(); offset += kChunkBytes) {
    message.Clear();
    message.mutable_covariance_chunk()->set_data(covariance->substr(offset, kChunkBytes));
    ok = writer->Write(message);
  }
  writer->WritesDone();
  return writer->Finish();
}

}  // namespace

std::optional<v1::TrajectoryFormat> ParseFormatFlag(std::string_view name) {
  if (name == "auto") return v1::TRAJECTORY_FORMAT_UNSPECIFIED;
  if (name == "tum") return v1::TRAJECTORY_FORMAT_TUM;
  if (name == "kitti") return v1::TRAJECTORY_FORMAT_KITTI;
  if (name == "euroc") return v1::TRAJECTORY_FORMAT_EUROC;
  return std::nullopt;
}

// add and replace-gt: the same upload with a different header.
int SequenceUpload(const Flags& f, bool replace) {
  auto format = ParseFormatFlag(f.format);
  if (!format) return Usage("--format must be tum, kitti, euroc or auto");
  auto content = Slurp(f.gt);
  if (!content) {
    std::cerr << "gtbench: cannot read " << f.gt << "\n";
    return kExitBadInput;
  }
  std::optional<std::string> covariance;
  if (!f.covariance.empty()) {
    covariance = Slurp(f.covariance);
    if (!covariance) {
      std::cerr << "gtbench: cannot read " << f.covariance << "\n";
      return kExitBadInput;
    }
  }
  const std::string covariance_name =
      f.covariance.empty() ? "" : std::filesystem::path(f.covariance).filename().string();
  int error = 0;
  auto client = Client::Connect(f.connection, &error);
  if (!client) return error;
  const std::string file_name = std::filesystem::path(f.gt).filename().string();
  v1::Sequence sequence;
  auto context = client->Context();
  grpc::Status status;
  if (replace) {
    v1::ReplaceGroundTruthRequest header;
    auto* h = header.mutable_header();
    h->set_sequence(SequenceNameOf(f.benchmark, f.id));
    h->set_format(*format);
    h->set_file_name(file_name);
    h->set_allow_repeated_stamps(f.allow_repeated_stamps);
    h->set_covariance_file_name(covariance_name);
    auto writer = client->scoring().ReplaceGroundTruth(context.get(), &sequence);
    status = StreamGroundTruth(writer, header, *content, covariance);
  } else {
    v1::CreateSequenceRequest header;
    auto* h = header.mutable_header();
    h->set_parent(BenchmarkNameOf(f.benchmark));
    h->set_sequence_id(f.id);
    h->mutable_sequence()->set_description(f.description);
    h->mutable_sequence()->set_hidden(f.hidden);
    h->set_format(*format);
    h->set_file_name(file_name);
    h->set_allow_repeated_stamps(f.allow_repeated_stamps);
    h->set_covariance_file_name(covariance_name);
    auto writer = client->scoring().CreateSequence(context.get(), &sequence);
    status = StreamGroundTruth(writer, header, *content, covariance);
  }
  if (!status.ok()) return ReportRpcError(status);
  if (f.json) PrintJson(sequence);
  else PrintSequence(sequence);
  return kExitOk;
}

int SequenceList(const Flags& f) {
  int error = 0;
  auto client = Client::Connect(f.connection, &error);
  if (!client) return error;
  v1::ListSequencesRequest request;
  request.set_parent(BenchmarkNameOf(f.benchmark));
  request.set_page_size(f.page_size);
  nlohmann::json all = nlohmann::json::array();
  while (true) {
    v1::ListSequencesResponse page;
    auto status = client->scoring().ListSequences(client->Context().get(), request, &page);
    if (!status.ok()) return ReportRpcError(status);
    for (const auto& s : page.sequences()) {
      if (f.json) all.push_back(MessageToJson(s));
      else PrintSequence(s);
    }
    if (page.next_page_token().empty()) break;
    request.set_page_token(page.next_page_token());
  }
  if (f.json) PrintJson(nlohmann::json{{"sequences", all}}, std::cout);
  return kExitOk;
}

}  // namespace gtbench::cli
