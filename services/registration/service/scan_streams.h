// The dataset streams a registration job reads and writes, found and
// checked once: a request names them, this answers with the stored stream
// or a refusal naming the request's field. A hidden dataset is NOT_FOUND to
// a caller who may not see it, with the same words as a missing one.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "services/ingestion/ingestion_store.h"

namespace gtbench::registration {

struct ReadAccess {
  bool may_read_hidden = false;  // curators
};

// `name` is datasets/{d}/streams/{s} of one of `kinds`.
absl::StatusOr<ingestion::StreamRef> FindStream(ingestion::IngestionStore& store,
                                                std::string_view name, std::string_view field,
                                                std::initializer_list<ingestion::StreamKind> kinds,
                                                ReadAccess access);

// The acquisition (seq, gateway) of a stream; `gateway` may be empty when
// one gateway used the number.
absl::StatusOr<ingestion::StoredAcquisition> FindScan(ingestion::IngestionStore& store,
                                                      const ingestion::StreamRef& stream,
                                                      uint64_t seq, std::string_view gateway,
                                                      std::string_view field);

// The acquisitions with device time in [from_ns, to_ns), in device-time
// order; RESOURCE_EXHAUSTED naming `field` past `limit`.
absl::StatusOr<std::vector<ingestion::StoredAcquisition>> ListAcquisitionRows(
    ingestion::IngestionStore& store, const ingestion::StreamRef& stream, int64_t from_ns,
    int64_t to_ns, size_t limit, std::string_view field);

}  // namespace gtbench::registration
