#include "services/registration/service/scan_streams.h"

#include <limits>

#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"
#include "common/strings/text_safety.h"
#include "services/ingestion/ingestion_proto.h"

namespace gtbench::registration {

using ingestion::StoredAcquisition;
using ingestion::StreamKind;
using ingestion::StreamRef;

absl::StatusOr<StreamRef> FindStream(ingestion::IngestionStore& store, std::string_view name,
                                     std::string_view field,
                                     std::initializer_list<StreamKind> kinds, ReadAccess access) {
  GTB_ASSIGN_OR_RETURN(auto ids, ingestion::ParseStreamName(name, field));
  auto dataset = store.GetDataset(ids.first);
  if (!dataset.ok() || (dataset->hidden && !access.may_read_hidden)) {
    if (dataset.ok() || absl::IsNotFound(dataset.status())) {
      return absl::NotFoundError(
          StrCat(field, ": dataset ", QuoteForMessage(ids.first), " does not exist"));
    }
    return dataset.status();
  }
  auto stream = store.GetStream(ids.first, ids.second);
  if (!stream.ok()) {
    if (absl::IsNotFound(stream.status())) {
      return absl::NotFoundError(StrCat(field, ": ", name, " does not exist"));
    }
    return stream.status();
  }
  std::string wanted;
  for (StreamKind kind : kinds) {
    if (stream->stream.kind == kind) return stream;
    wanted += StrCat(wanted.empty() ? "" : " or ", ingestion::kStreamKinds.Name(kind));
  }
  return absl::InvalidArgumentError(
      StrCat(field, ": ", name, " is a ", ingestion::kStreamKinds.Name(stream->stream.kind),
             " stream; registration reads ", wanted, " here"));
}

absl::StatusOr<StoredAcquisition> FindScan(ingestion::IngestionStore& store,
                                           const StreamRef& stream, uint64_t seq,
                                           std::string_view gateway, std::string_view field) {
  if (seq > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) {
    return absl::InvalidArgumentError(StrCat(field, ".sequence_number: too large"));
  }
  std::vector<StoredAcquisition> found;
  if (!gateway.empty()) {
    auto valid = ingestion::ValidateGatewayName(gateway);
    if (!valid.ok()) return absl::InvalidArgumentError(StrCat(field, ".gateway: ", valid.message()));
    GTB_ASSIGN_OR_RETURN(auto one, store.FindAcquisition(stream.row_id, gateway,
                                                         static_cast<int64_t>(seq)));
    if (one) found.push_back(std::move(*one));
  } else {
    GTB_ASSIGN_OR_RETURN(found, store.FindBySeq(stream.row_id, static_cast<int64_t>(seq)));
  }
  const std::string name = ingestion::StreamName(stream.stream.dataset_id, stream.stream.id);
  if (found.empty()) {
    return absl::NotFoundError(StrCat(field, ": ", name, " has no acquisition ", seq));
  }
  if (found.size() > 1) {
    return absl::FailedPreconditionError(
        StrCat(field, ": acquisition ", seq, " of ", name,
               " came from several gateways: name one in ", field, ".gateway"));
  }
  return std::move(found[0]);
}

absl::StatusOr<std::vector<StoredAcquisition>> ListAcquisitionRows(
    ingestion::IngestionStore& store, const StreamRef& stream, int64_t from_ns, int64_t to_ns,
    size_t limit, std::string_view field) {
  std::vector<StoredAcquisition> rows;
  bool too_many = false;
  const absl::Status scanned = store.ScanAcquisitions(
      stream.row_id, from_ns, to_ns, 256, [&](std::vector<StoredAcquisition>& batch) {
        for (StoredAcquisition& row : batch) {
          if (rows.size() == limit) {
            too_many = true;
            return absl::CancelledError("past the limit");
          }
          rows.push_back(std::move(row));
        }
        return absl::OkStatus();
      });
  if (!scanned.ok() && !too_many) return scanned;
  if (too_many) {
    return absl::ResourceExhaustedError(
        StrCat(field, ": more than ", limit, " acquisitions in the window; narrow from_ns/to_ns"));
  }
  return rows;
}

}  // namespace gtbench::registration
