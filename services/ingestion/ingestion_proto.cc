#include "services/ingestion/ingestion_proto.h"

#include <cmath>
#include <limits>


#include "common/server/deterministic_bytes.h"
#include "common/server/resource_name.h"
#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"
#include "common/strings/text_safety.h"
#include "common/trajectory/pose_checks.h"

namespace gtbench::ingestion {
namespace {

bool Finite(double v) { return std::isfinite(v); }
bool FiniteOrNaN(double v) { return std::isfinite(v) || std::isnan(v); }

absl::Status Bad(std::string_view where, std::string_view what) {
  return absl::InvalidArgumentError(StrCat(where, ": ", what));
}

absl::Status CheckCovariance(const v1::Covariance& covariance, int dim, std::string_view where) {
  const int n = covariance.values_size();
  if (n != 0 && n != dim * dim) {
    return Bad(where, StrCat("covariance has ", n, " values, expected 0 or ", dim * dim));
  }
  for (int i = 0; i < n; ++i) {
    if (!Finite(covariance.values(i))) {
      return Bad(where, StrCat("covariance value ", i, " is not finite"));
    }
  }
  for (int r = 0; r < dim && n; ++r) {
    if (covariance.values(r * dim + r) < 0) {
      return Bad(where, StrCat("covariance diagonal ", r, " is negative"));
    }
  }
  return absl::OkStatus();
}

absl::Status CheckPose(const v1::Pose& p, std::string_view where) {
  for (double v : {p.x(), p.y(), p.z(), p.qw(), p.qx(), p.qy(), p.qz()}) {
    if (!Finite(v)) return Bad(where, "pose has a non-finite value");
  }
  // The tolerance the trajectory readers apply, with their message.
  const Eigen::Quaterniond q(p.qw(), p.qx(), p.qy(), p.qz());
  if (!internal::HasNearUnitNorm(q)) return Bad(where, internal::QuaternionNormProblem(q));
  return absl::OkStatus();
}

// 2^18 ranges (and as many intensities) keep one scan at 2 MiB, so a read-back
// batch stays under the 4 MiB a default client accepts. Real scanners send
// about a thousand (UTM-30LX 1081, LMS1xx 1141).
constexpr int kMaxScanRanges = 1 << 18;

absl::Status CheckPlanarScan(const v1::PlanarScanPayload& s, std::string_view where) {
  if (!Finite(s.angle_min_rad()) || !Finite(s.angle_increment_rad()) || !Finite(s.scan_time_s())) {
    return Bad(where, "scan angles and time must be finite");
  }
  if (!(s.range_min_m() >= 0) || !(s.range_max_m() >= s.range_min_m()) ||
      !Finite(s.range_max_m())) {
    return Bad(where, "range_min_m and range_max_m must be finite with 0 <= min <= max");
  }
  if (s.ranges_m_size() > kMaxScanRanges) {
    return Bad(where, StrCat("a scan holds at most ", kMaxScanRanges, " ranges"));
  }
  for (int i = 0; i < s.ranges_m_size(); ++i) {
    const float r = s.ranges_m(i);
    // NaN: no return; +inf: nothing within range (as ROS writes it).
    if (!(std::isnan(r) || r >= 0)) return Bad(where, StrCat("range ", i, " is negative"));
  }
  if (s.intensities_size() != 0 && s.intensities_size() != s.ranges_m_size()) {
    return Bad(where, StrCat(s.intensities_size(), " intensities for ", s.ranges_m_size(),
                             " ranges"));
  }
  return absl::OkStatus();
}

absl::Status CheckPrism(const v1::PrismPayload& p, std::string_view where) {
  GTB_RETURN_IF_ERROR(CheckText(p.target(), StrCat(where, ": target"), {64, true, false}));
  if (!(std::isnan(p.slope_distance_m()) ||
        (Finite(p.slope_distance_m()) && p.slope_distance_m() >= 0))) {
    return Bad(where, "slope_distance_m must be NaN (angles only) or a finite distance >= 0");
  }
  if (p.has_coordinates()) {
    // A coordinate reading (TMC_GetCoordinate) comes without polar values.
    if (!Finite(p.e_m()) || !Finite(p.n_m()) || !Finite(p.h_m())) {
      return Bad(where, "coordinates must be finite");
    }
    if (std::isinf(p.hz_rad()) || std::isinf(p.v_rad())) {
      return Bad(where, "angles must be finite or NaN (none) beside coordinates");
    }
    return absl::OkStatus();
  }
  if (!Finite(p.hz_rad()) || !Finite(p.v_rad())) return Bad(where, "angles must be finite");
  if (!p.angles_only() && std::isnan(p.slope_distance_m())) {
    return Bad(where, "a reading with a distance needs slope_distance_m (or angles_only)");
  }
  return absl::OkStatus();
}

absl::Status CheckImu(const v1::ImuPayload& m, std::string_view where) {
  if (m.angular_velocity_radps_size() != 3 || m.linear_acceleration_mps2_size() != 3) {
    return Bad(where, "angular_velocity_radps and linear_acceleration_mps2 need 3 values each");
  }
  if (m.orientation_size() != 0 && m.orientation_size() != 4) {
    return Bad(where, "orientation needs 0 or 4 values (w x y z)");
  }
  for (double v : m.angular_velocity_radps()) if (!Finite(v)) return Bad(where, "non-finite value");
  for (double v : m.linear_acceleration_mps2()) if (!Finite(v)) return Bad(where, "non-finite value");
  for (double v : m.orientation()) if (!Finite(v)) return Bad(where, "non-finite value");
  return absl::OkStatus();
}

absl::Status CheckGnss(const v1::GnssPayload& g, std::string_view where) {
  if (!(std::abs(g.latitude_rad()) <= M_PI / 2) || !(std::abs(g.longitude_rad()) <= M_PI)) {
    return Bad(where, "latitude must be within ±pi/2 and longitude within ±pi");
  }
  if (!Finite(g.altitude_m()) || !Finite(g.geoid_separation_m()) || !FiniteOrNaN(g.hdop())) {
    return Bad(where, "altitude, geoid separation and hdop must be finite");
  }
  for (double s : {g.latitude_sigma_m(), g.longitude_sigma_m(), g.altitude_sigma_m()}) {
    if (!(std::isnan(s) || (Finite(s) && s >= 0))) {
      return Bad(where, "sigmas must be NaN (no GST) or finite and >= 0");
    }
  }
  return absl::OkStatus();
}

}  // namespace

std::string DatasetName(std::string_view id) { return StrCat("datasets/", id); }

std::string StreamName(std::string_view dataset_id, std::string_view stream_id) {
  return StrCat("datasets/", dataset_id, "/streams/", stream_id);
}

absl::StatusOr<std::string> ParseDatasetName(std::string_view name, std::string_view field) {
  GTB_ASSIGN_OR_RETURN(auto ids, ParseResourceName(name, "datasets/{dataset}", field));
  return ids[0];
}

absl::StatusOr<std::pair<std::string, std::string>> ParseStreamName(std::string_view name,
                                                                    std::string_view field) {
  GTB_ASSIGN_OR_RETURN(auto ids,
                       ParseResourceName(name, "datasets/{dataset}/streams/{stream}", field));
  return std::make_pair(ids[0], ids[1]);
}

v1::Dataset DatasetToProto(const Dataset& d) {
  v1::Dataset p;
  p.set_name(DatasetName(d.id));
  p.set_title(d.title);
  p.set_location(d.location);
  p.set_structure(static_cast<v1::EnvironmentStructure>(kStructures.ToProto(d.structure)));
  p.set_setting(static_cast<v1::EnvironmentSetting>(kSettings.ToProto(d.setting)));
  p.set_dynamics(static_cast<v1::SceneDynamics>(kDynamics.ToProto(d.dynamics)));
  p.set_lighting(static_cast<v1::Lighting>(kLightings.ToProto(d.lighting)));
  p.set_notes(d.notes);
  p.set_hidden(d.hidden);
  p.set_create_time_ns(d.create_time_ns);
  p.set_creator(d.creator);
  return p;
}

absl::StatusOr<Dataset> DatasetFromProto(std::string_view id, const v1::Dataset& p) {
  Dataset d;
  d.id = std::string(id);
  d.title = p.title();
  d.location = p.location();
  GTB_ASSIGN_OR_RETURN(d.structure, kStructures.FromProto(p.structure(), "dataset.structure"));
  GTB_ASSIGN_OR_RETURN(d.setting, kSettings.FromProto(p.setting(), "dataset.setting"));
  GTB_ASSIGN_OR_RETURN(d.dynamics, kDynamics.FromProto(p.dynamics(), "dataset.dynamics"));
  GTB_ASSIGN_OR_RETURN(d.lighting, kLightings.FromProto(p.lighting(), "dataset.lighting"));
  d.notes = p.notes();
  d.hidden = p.hidden();
  return d;
}

v1::Stream StreamToProto(const Stream& s) {
  v1::Stream p;
  p.set_name(StreamName(s.dataset_id, s.id));
  p.set_kind(static_cast<v1::StreamKind>(kStreamKinds.ToProto(s.kind)));
  p.set_device(s.device);
  p.set_frame(s.frame);
  if (s.kind == StreamKind::kPointCloud) {
    p.set_cloud_encoding(static_cast<v1::CloudEncoding>(kCloudEncodings.ToProto(s.cloud_encoding)));
    p.set_quantization_bits(s.quantization_bits);
  }
  p.set_create_time_ns(s.create_time_ns);
  p.set_acquisition_count(s.acquisition_count);
  p.set_first_device_time_ns(s.first_device_time_ns);
  p.set_last_device_time_ns(s.last_device_time_ns);
  return p;
}

absl::StatusOr<Stream> StreamFromProto(std::string_view dataset_id, std::string_view stream_id,
                                       const v1::Stream& p) {
  Stream s;
  s.dataset_id = std::string(dataset_id);
  s.id = std::string(stream_id);
  GTB_ASSIGN_OR_RETURN(s.kind, kStreamKinds.FromProto(p.kind(), "stream.kind"));
  s.device = p.device();
  s.frame = p.frame();
  GTB_ASSIGN_OR_RETURN(s.cloud_encoding,
                       kCloudEncodings.FromProto(p.cloud_encoding(), "stream.cloud_encoding"));
  s.quantization_bits = p.quantization_bits() == 0 ? kDefaultQuantizationBits
                                                   : p.quantization_bits();
  return s;
}

absl::StatusOr<StreamKind> PayloadKind(const v1::Acquisition& a) {
  switch (a.payload_case()) {
    case v1::Acquisition::kPointCloud: return StreamKind::kPointCloud;
    case v1::Acquisition::kPlanarScan: return StreamKind::kPlanarScan;
    case v1::Acquisition::kPrism: return StreamKind::kPrism;
    case v1::Acquisition::kPose: return StreamKind::kPose6Dof;
    case v1::Acquisition::kPlanarPose: return StreamKind::kPose3Dof;
    case v1::Acquisition::kOdometry: return StreamKind::kOdometry;
    case v1::Acquisition::kImu: return StreamKind::kImu;
    case v1::Acquisition::kGnss: return StreamKind::kGnss;
    case v1::Acquisition::kTvsAngles: return StreamKind::kTvsAngles;
    case v1::Acquisition::PAYLOAD_NOT_SET: break;
  }
  return absl::InvalidArgumentError("payload: none is set");
}

absl::Status CheckPayload(const v1::Acquisition& a, StreamKind kind, std::string_view where) {
  GTB_ASSIGN_OR_RETURN(StreamKind given, PayloadKind(a));
  if (given != kind) {
    return Bad(where, StrCat("a ", kStreamKinds.Name(given), " payload on a ",
                             kStreamKinds.Name(kind), " stream"));
  }
  switch (a.payload_case()) {
    case v1::Acquisition::kPlanarScan: return CheckPlanarScan(a.planar_scan(), where);
    case v1::Acquisition::kPrism: return CheckPrism(a.prism(), where);
    case v1::Acquisition::kPose:
      GTB_RETURN_IF_ERROR(CheckPose(a.pose().pose(), where));
      return CheckCovariance(a.pose().covariance(), 6, where);
    case v1::Acquisition::kPlanarPose: {
      const auto& p = a.planar_pose();
      if (!Finite(p.x_m()) || !Finite(p.y_m()) || !Finite(p.theta_rad())) {
        return Bad(where, "planar pose has a non-finite value");
      }
      return CheckCovariance(p.covariance(), 3, where);
    }
    case v1::Acquisition::kOdometry: {
      const auto& o = a.odometry();
      if (o.has_pose() && (!Finite(o.x_m()) || !Finite(o.y_m()) || !Finite(o.theta_rad()))) {
        return Bad(where, "odometry pose has a non-finite value");
      }
      return absl::OkStatus();
    }
    case v1::Acquisition::kImu: return CheckImu(a.imu(), where);
    case v1::Acquisition::kGnss: return CheckGnss(a.gnss(), where);
    case v1::Acquisition::kTvsAngles: {
      const auto& t = a.tvs_angles();
      if (!Finite(t.beta_rad()) || !Finite(t.b_rad()) || !Finite(t.c_rad()) ||
          !(Finite(t.base_m()) && t.base_m() > 0)) {
        return Bad(where, "TVS angles must be finite and base_m > 0");
      }
      return absl::OkStatus();
    }
    case v1::Acquisition::kPointCloud:
    case v1::Acquisition::PAYLOAD_NOT_SET: break;
  }
  return absl::OkStatus();
}

std::string SerializePayload(const v1::Acquisition& a) {
  const google::protobuf::Message* payload = nullptr;
  switch (a.payload_case()) {
    case v1::Acquisition::kPlanarScan: payload = &a.planar_scan(); break;
    case v1::Acquisition::kPrism: payload = &a.prism(); break;
    case v1::Acquisition::kPose: payload = &a.pose(); break;
    case v1::Acquisition::kPlanarPose: payload = &a.planar_pose(); break;
    case v1::Acquisition::kOdometry: payload = &a.odometry(); break;
    case v1::Acquisition::kImu: payload = &a.imu(); break;
    case v1::Acquisition::kGnss: payload = &a.gnss(); break;
    case v1::Acquisition::kTvsAngles: payload = &a.tvs_angles(); break;
    case v1::Acquisition::kPointCloud:
    case v1::Acquisition::PAYLOAD_NOT_SET: return {};
  }
  return DeterministicBytes(*payload);
}

absl::StatusOr<v1::Acquisition> AcquisitionToProto(const StoredAcquisition& s,
                                                   std::string_view stream_name, StreamKind kind,
                                                   bool include_payload) {
  v1::Acquisition a;
  a.set_stream(std::string(stream_name));
  a.set_sequence_number(static_cast<uint64_t>(s.seq));
  a.set_device_time_ns(s.device_time_ns);
  a.set_receive_time_ns(s.receive_time_ns);
  a.set_gateway(s.gateway);
  a.set_payload_sha256(s.payload_sha256);
  if (kind == StreamKind::kPointCloud) {
    auto* cloud = a.mutable_point_cloud();
    cloud->set_point_count(static_cast<uint64_t>(s.point_count));
    cloud->set_has_intensity(s.has_intensity);
    cloud->set_size_bytes(static_cast<uint64_t>(s.point_count) * (s.has_intensity ? 16 : 12));
    cloud->set_sha256(s.payload_sha256);
    cloud->set_decoded_sha256(s.decoded_sha256);
    cloud->set_stored_bytes(static_cast<uint64_t>(s.stored_bytes));
    return a;
  }
  if (!include_payload) return a;
  google::protobuf::Message* payload = nullptr;
  switch (kind) {
    case StreamKind::kPlanarScan: payload = a.mutable_planar_scan(); break;
    case StreamKind::kPrism: payload = a.mutable_prism(); break;
    case StreamKind::kPose6Dof: payload = a.mutable_pose(); break;
    case StreamKind::kPose3Dof: payload = a.mutable_planar_pose(); break;
    case StreamKind::kOdometry: payload = a.mutable_odometry(); break;
    case StreamKind::kImu: payload = a.mutable_imu(); break;
    case StreamKind::kGnss: payload = a.mutable_gnss(); break;
    case StreamKind::kTvsAngles: payload = a.mutable_tvs_angles(); break;
    case StreamKind::kPointCloud: break;
  }
  if (payload && !payload->ParseFromString(s.payload)) {
    return absl::DataLossError(StrCat("the stored payload of ", stream_name, " sequence number ",
                                      s.seq, " does not parse"));
  }
  return a;
}

}  // namespace gtbench::ingestion
