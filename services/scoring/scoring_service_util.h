// Helpers the scoring service's two adapter files share: bounded reads of
// upload streams.
#pragma once

#include <charconv>
#include <memory>
#include <optional>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>

#include <grpcpp/grpcpp.h>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/status/status_macros.h"
#include "common/server/pagination.h"
#include "common/server/uploaded_file.h"
#include "common/trajectory/stream_parser.h"
#include "common/strings/str_cat.h"
#include "common/strings/text_safety.h"
#include "common/trajectory/pose_covariances.h"

namespace gtbench::scoring_service_internal {

// A client that cancels (or dies) ends the stream as a normal end would look
// to the reader; only the context tells them apart.
inline absl::Status CheckStreamEnded(grpc::ServerContext* context) {
  if (context->IsCancelled()) {
    return absl::CancelledError("the upload was cancelled before it ended: nothing was stored");
  }
  return absl::OkStatus();
}

template <typename Header>
struct GroundTruthUpload {
  Header header;
  Trajectory trajectory;
  PoseCovariances covariances;  // dim 0 when none was sent
};

// A ground-truth upload: the header (declaring the file's size_bytes and
// sha256, and the covariance file's when one is sent) first, then FileChunk
// messages of the GT, parsed as they arrive so the text is never held whole,
// then the covariance file's (kept whole: it is parsed against the finished
// GT, whose stamps it must repeat; the declared size bounds it by `limit`).
// `open` makes the parser from the header. Accepted only when the stream
// ended normally and both files are whole.
template <typename Request, typename Open>
absl::StatusOr<GroundTruthUpload<typename Request::Header>> ReadTrajectoryUpload(
    grpc::ServerContext* context, grpc::ServerReader<Request>* reader, int64_t limit,
    const Open& open) {
  Request message;
  if (!reader->Read(&message) || !message.has_header()) {
    return absl::InvalidArgumentError("header: the first message must carry it");
  }
  GroundTruthUpload<typename Request::Header> upload;
  upload.header = message.header();
  const auto& header = upload.header;
  GTB_ASSIGN_OR_RETURN(UploadedFile file,
                       UploadedFile::Declare(header.size_bytes(), header.sha256(), limit, "header"));
  const bool with_covariance =
      header.covariance_size_bytes() != 0 || !header.covariance_sha256().empty();
  std::optional<UploadedFile> covariance_file;
  if (with_covariance) {
    GTB_RETURN_IF_ERROR(CheckText(header.covariance_file_name(), "header.covariance_file_name",
                                  {.max_bytes = 255, .allow_empty = true}));
    GTB_ASSIGN_OR_RETURN(covariance_file,
                         UploadedFile::Declare(header.covariance_size_bytes(),
                                               header.covariance_sha256(), limit,
                                               "header.covariance"));
  }
  GTB_ASSIGN_OR_RETURN(std::unique_ptr<TrajectoryStreamParser> parser, open(header));
  bool in_covariance = false;
  while (reader->Read(&message)) {
    if (message.has_chunk() && !in_covariance) {
      GTB_RETURN_IF_ERROR(file.Consume(message.chunk().data()));
      GTB_RETURN_IF_ERROR(parser->Feed(message.chunk().data()));
    } else if (message.has_covariance_chunk() && covariance_file) {
      in_covariance = true;
      GTB_RETURN_IF_ERROR(covariance_file->Append(message.covariance_chunk().data()));
    } else if (message.has_covariance_chunk()) {
      return absl::InvalidArgumentError(
          "covariance_chunk: the header declared no covariance file "
          "(covariance_size_bytes, covariance_sha256)");
    } else if (message.has_chunk()) {
      return absl::InvalidArgumentError("chunk: ground-truth data after the covariance file");
    } else {
      return absl::InvalidArgumentError("chunk: expected file data after the header");
    }
  }
  GTB_RETURN_IF_ERROR(CheckStreamEnded(context));
  GTB_RETURN_IF_ERROR(file.Finish());
  GTB_ASSIGN_OR_RETURN(upload.trajectory, parser->Finish());
  if (covariance_file) {
    GTB_RETURN_IF_ERROR(covariance_file->Finish());
    const std::string source = header.covariance_file_name().empty()
                                   ? std::string("covariance file")
                                   : header.covariance_file_name();
    GTB_ASSIGN_OR_RETURN(upload.covariances,
                         ParseCovarianceCsv(covariance_file->content(), source, upload.trajectory));
  }
  return upload;
}

}  // namespace gtbench::scoring_service_internal
