// Helpers the scoring service's two adapter files share: bounded reads of
// upload streams.
#pragma once

#include <charconv>
#include <memory>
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

namespace gtbench::scoring_service_internal {

// A client that cancels (or dies) ends the stream as a normal end would look
// to the reader; only the context tells them apart.
inline absl::Status CheckStreamEnded(grpc::ServerContext* context) {
  if (context->IsCancelled()) {
    return absl::CancelledError("the upload was cancelled before it ended: nothing was stored");
  }
  return absl::OkStatus();
}

// A ground-truth upload: the header (declaring the file's size_bytes and
// sha256) first, then FileChunk messages, parsed as they arrive so the text
// is never held whole. `open` makes the parser from the header. Accepted only
// when the stream ended normally and the file is whole.
template <typename Request, typename Open>
absl::StatusOr<std::pair<typename Request::Header, Trajectory>> ReadTrajectoryUpload(
    grpc::ServerContext* context, grpc::ServerReader<Request>* reader, int64_t limit,
    const Open& open) {
  Request message;
  if (!reader->Read(&message) || !message.has_header()) {
    return absl::InvalidArgumentError("header: the first message must carry it");
  }
  auto header = message.header();
  GTB_ASSIGN_OR_RETURN(UploadedFile file,
                       UploadedFile::Declare(header.size_bytes(), header.sha256(), limit, "header"));
  GTB_ASSIGN_OR_RETURN(std::unique_ptr<TrajectoryStreamParser> parser, open(header));
  while (reader->Read(&message)) {
    if (!message.has_chunk()) {
      return absl::InvalidArgumentError("chunk: expected file data after the header");
    }
    GTB_RETURN_IF_ERROR(file.Consume(message.chunk().data()));
    GTB_RETURN_IF_ERROR(parser->Feed(message.chunk().data()));
  }
  GTB_RETURN_IF_ERROR(CheckStreamEnded(context));
  GTB_RETURN_IF_ERROR(file.Finish());
  GTB_ASSIGN_OR_RETURN(Trajectory trajectory, parser->Finish());
  return std::make_pair(std::move(header), std::move(trajectory));
}

}  // namespace gtbench::scoring_service_internal
