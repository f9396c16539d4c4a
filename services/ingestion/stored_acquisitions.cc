#include "services/ingestion/stored_acquisitions.h"

#include "common/crypto/sha256.h"
#include "common/pointcloud/cloud_codec.h"
#include "common/pointcloud/cloud_payload.h"
#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"
#include "services/ingestion/ingestion_proto.h"

namespace gtbench::ingestion {
namespace {

IncomingAcquisition Base(const StreamRef& stream, std::string_view gateway, int64_t seq,
                         int64_t device_time_ns, int64_t receive_time_ns) {
  IncomingAcquisition in;
  in.stream_row = stream.row_id;
  in.stream_id = stream.stream.id;
  in.stored.gateway = std::string(gateway);
  in.stored.seq = seq;
  in.stored.device_time_ns = device_time_ns;
  in.stored.receive_time_ns = receive_time_ns;
  return in;
}

}  // namespace

absl::StatusOr<PointCloud> ReadStoredCloud(const IngestionStore& store,
                                           const StoredAcquisition& a, std::string_view where) {
  if (!a.cloud) return absl::FailedPreconditionError(StrCat(where, ": not a point cloud"));
  auto stored = store.GetBlob(a.blob);
  if (!stored.ok()) {
    return absl::DataLossError(StrCat(where, ": its stored cloud cannot be read: ",
                                      stored.status().message()));
  }
  const uint64_t n = static_cast<uint64_t>(a.point_count);
  GTB_ASSIGN_OR_RETURN(const std::string payload,
                       DecodeCloud(*stored, a.encoding, n, a.has_intensity, a.decoded_sha256));
  return UnpackCloudPayload(payload, n, a.has_intensity, where);
}

absl::StatusOr<IncomingAcquisition> CloudAcquisition(const StreamRef& stream,
                                                     std::string_view gateway, int64_t seq,
                                                     int64_t device_time_ns,
                                                     int64_t receive_time_ns,
                                                     const PointCloud& cloud) {
  if (stream.stream.kind != StreamKind::kPointCloud) {
    return absl::FailedPreconditionError(
        StrCat(stream.stream.id, " is a ", kStreamKinds.Name(stream.stream.kind),
               " stream, not a point-cloud one"));
  }
  IncomingAcquisition in = Base(stream, gateway, seq, device_time_ns, receive_time_ns);
  const std::string payload = PackCloudPayload(cloud);
  CloudCodecOptions options;
  options.encoding = stream.stream.cloud_encoding;
  options.quantization_bits = stream.stream.quantization_bits;
  GTB_ASSIGN_OR_RETURN(EncodedCloud encoded,
                       EncodeCloud(payload, cloud.size(), cloud.has_intensities(), options));
  in.stored.payload_sha256 = Sha256Hex(payload);
  in.stored.cloud = true;
  in.stored.point_count = static_cast<int64_t>(cloud.size());
  in.stored.has_intensity = cloud.has_intensities();
  in.stored.encoding = stream.stream.cloud_encoding;
  in.stored.decoded_sha256 = std::move(encoded.decoded_payload_sha256);
  in.stored.stored_bytes = static_cast<int64_t>(encoded.bytes.size());
  in.blob_bytes = std::move(encoded.bytes);
  return in;
}

absl::StatusOr<IncomingAcquisition> PayloadAcquisition(const StreamRef& stream,
                                                       std::string_view gateway, int64_t seq,
                                                       int64_t device_time_ns,
                                                       int64_t receive_time_ns,
                                                       const v1::Acquisition& a) {
  if (a.has_point_cloud()) {
    return absl::InvalidArgumentError("a point cloud goes through CloudAcquisition");
  }
  GTB_RETURN_IF_ERROR(CheckPayload(a, stream.stream.kind,
                                   StrCat("stream '", stream.stream.id, "' sequence number ", seq)));
  IncomingAcquisition in = Base(stream, gateway, seq, device_time_ns, receive_time_ns);
  in.stored.payload = SerializePayload(a);
  in.stored.payload_sha256 = Sha256Hex(in.stored.payload);
  return in;
}

}  // namespace gtbench::ingestion
