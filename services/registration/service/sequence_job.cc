// Sequence registration as an operation: the scans of a point-cloud stream
// read (and thinned) once, registered pair by pair and optimised as a pose
// graph, then the optimised poses stored as a pose-6dof stream and the
// scans, read again and moved, as one globally consistent cloud.
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include <Eigen/Geometry>

#include "common/geometry/se3.h"
#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"
#include "services/ingestion/ingestion_proto.h"
#include "services/ingestion/stored_acquisitions.h"
#include "services/registration/filters.h"
#include "services/registration/sequence_registration.h"
#include "services/registration/service/map_builder.h"
#include "services/registration/service/registration_job.h"
#include "services/registration/service/registration_proto.h"

namespace gtbench::registration {
namespace {

using ingestion::StoredAcquisition;
using ingestion::StreamKind;
using ingestion::StreamRef;

constexpr int64_t kDefaultPoseGapNs = 1'000'000'000;
constexpr int kDefaultMapBits = 16;

// Everything a request names, resolved and checked.
struct Plan {
  StreamRef scans;
  std::optional<StreamRef> initial_poses;
  int64_t pose_gap_ns = kDefaultPoseGapNs;
  Eigen::Matrix4d T_body_scanner = Eigen::Matrix4d::Identity();
  PairSettings settings;
  SequenceOptions sequence;
  int64_t from_ns = std::numeric_limits<int64_t>::min();
  int64_t to_ns = std::numeric_limits<int64_t>::max();
  std::vector<StoredAcquisition> rows;
};

// An output stream: absent, or of `kind` and empty, or holding what
// `gateway` wrote (a re-run). FAILED_PRECONDITION otherwise.
absl::Status CheckOutput(ingestion::IngestionStore& store, std::string_view dataset,
                         std::string_view id, StreamKind kind, std::string_view field,
                         std::string_view gateway) {
  auto valid = ingestion::ValidateStreamId(id);
  if (!valid.ok()) return absl::InvalidArgumentError(StrCat(field, ": ", valid.message()));
  auto existing = store.GetStream(dataset, id);
  if (absl::IsNotFound(existing.status())) return absl::OkStatus();
  GTB_RETURN_IF_ERROR(existing.status());
  const std::string name = ingestion::StreamName(dataset, id);
  if (existing->stream.kind != kind) {
    return absl::FailedPreconditionError(
        StrCat(field, ": ", name, " exists as a ",
               ingestion::kStreamKinds.Name(existing->stream.kind), " stream; name a new one"));
  }
  if (existing->stream.acquisition_count == 0) return absl::OkStatus();
  if (!gateway.empty()) {
    GTB_ASSIGN_OR_RETURN(auto ours, store.FindAcquisition(existing->row_id, gateway, 0));
    if (ours) return absl::OkStatus();
  }
  return absl::FailedPreconditionError(
      StrCat(field, ": ", name, " already holds ", existing->stream.acquisition_count,
             " acquisitions; name a new stream"));
}

absl::StatusOr<Plan> MakePlan(const v1::SequenceRegistrationRequest& r,
                              const RegistrationJobDeps& deps, std::string_view gateway) {
  Plan plan;
  const ReadAccess curator{true};
  GTB_ASSIGN_OR_RETURN(plan.scans, FindStream(deps.ingestion, r.scans(), "request.scans",
                                              {StreamKind::kPointCloud}, curator));
  const std::string& dataset = plan.scans.stream.dataset_id;
  if (r.has_from_ns()) plan.from_ns = r.from_ns();
  if (r.has_to_ns()) plan.to_ns = r.to_ns();
  if (plan.from_ns >= plan.to_ns) {
    return absl::InvalidArgumentError("request.from_ns: not before to_ns");
  }
  if (!r.initial_poses().empty()) {
    GTB_ASSIGN_OR_RETURN(StreamRef poses,
                         FindStream(deps.ingestion, r.initial_poses(), "request.initial_poses",
                                    {StreamKind::kPose6Dof, StreamKind::kPose3Dof,
                                     StreamKind::kOdometry},
                                    curator));
    if (poses.stream.dataset_id != dataset) {
      return absl::InvalidArgumentError(
          "request.initial_poses: must be a stream of the scans' dataset");
    }
    plan.initial_poses = std::move(poses);
  }
  if (r.initial_pose_gap_ns() < 0) {
    return absl::InvalidArgumentError("request.initial_pose_gap_ns: must be >= 0");
  }
  if (r.initial_pose_gap_ns() > 0) plan.pose_gap_ns = r.initial_pose_gap_ns();
  GTB_ASSIGN_OR_RETURN(plan.T_body_scanner,
                       TransformFromProto(r.body_from_scanner(), "request.body_from_scanner"));
  GTB_ASSIGN_OR_RETURN(plan.settings,
                       SettingsFromProto(r.settings(), deps.max_threads, "request.settings"));
  if (plan.settings.global) {
    return absl::InvalidArgumentError(
        "request.settings.global: not for sequences (give initial_poses, or none)");
  }
  plan.sequence.icp = plan.settings.icp;
  if (!(std::isfinite(r.pair_distance_m()) && r.pair_distance_m() >= 0)) {
    return absl::InvalidArgumentError("request.pair_distance_m: must be finite and >= 0");
  }
  plan.sequence.pair_distance_m = r.pair_distance_m();
  if (!(r.min_fitness() >= 0 && r.min_fitness() <= 1)) {
    return absl::InvalidArgumentError("request.min_fitness: must be in [0, 1]");
  }
  plan.sequence.min_fitness = r.min_fitness() == 0 ? 0.3 : r.min_fitness();
  if (r.pose_stream().empty()) {
    return absl::InvalidArgumentError("request.pose_stream: required (a new stream id)");
  }
  GTB_RETURN_IF_ERROR(CheckOutput(deps.ingestion, dataset, r.pose_stream(),
                                  StreamKind::kPose6Dof, "request.pose_stream", gateway));
  if (!r.map_stream().empty()) {
    if (r.map_stream() == r.pose_stream()) {
      return absl::InvalidArgumentError("request.map_stream: the same stream as pose_stream");
    }
    GTB_RETURN_IF_ERROR(CheckOutput(deps.ingestion, dataset, r.map_stream(),
                                    StreamKind::kPointCloud, "request.map_stream", gateway));
  }
  if (!(std::isfinite(r.map_voxel_m()) && r.map_voxel_m() >= 0)) {
    return absl::InvalidArgumentError("request.map_voxel_m: must be finite and >= 0");
  }
  if (r.map_quantization_bits() != 0 &&
      (r.map_quantization_bits() < ingestion::kMinQuantizationBits ||
       r.map_quantization_bits() > ingestion::kMaxQuantizationBits)) {
    return absl::InvalidArgumentError(StrCat("request.map_quantization_bits: outside ",
                                             ingestion::kMinQuantizationBits, "..",
                                             ingestion::kMaxQuantizationBits));
  }
  GTB_ASSIGN_OR_RETURN(plan.rows,
                       ListAcquisitionRows(deps.ingestion, plan.scans, plan.from_ns, plan.to_ns,
                                           kMaxSequenceScans, "request.scans"));
  if (plan.rows.size() < 2) {
    return absl::FailedPreconditionError(
        StrCat("request.scans: ", plan.rows.size(),
               " scans in the window; a sequence needs at least 2"));
  }
  for (const StoredAcquisition& row : plan.rows) {
    if (row.point_count > kMaxCloudPoints) {
      return absl::ResourceExhaustedError(
          StrCat("request.scans: acquisition ", row.seq, " has ", row.point_count,
                 " points; at most ", kMaxCloudPoints, " per scan"));
    }
  }
  return plan;
}

SE3 SE3Of(const v1::Pose& p) {
  SE3 T;
  T.R = Eigen::Quaterniond(p.qw(), p.qx(), p.qy(), p.qz()).normalized().toRotationMatrix();
  T.t = {p.x(), p.y(), p.z()};
  return T;
}

Eigen::Matrix4d MatrixOf(const SE3& T) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M.topLeftCorner<3, 3>() = T.R;
  M.topRightCorner<3, 1>() = T.t;
  return M;
}

// T_world_scanner at each scan's device time from the initial-pose stream
// (identities without one).
absl::StatusOr<std::vector<Eigen::Matrix4d>> InitialPoses(const Plan& plan,
                                                          const RegistrationJobDeps& deps) {
  std::vector<Eigen::Matrix4d> out(plan.rows.size(), Eigen::Matrix4d::Identity());
  if (!plan.initial_poses) return out;
  const StreamRef& ref = *plan.initial_poses;
  const std::string name = ingestion::StreamName(ref.stream.dataset_id, ref.stream.id);
  std::vector<std::pair<int64_t, SE3>> poses;
  GTB_RETURN_IF_ERROR(deps.ingestion.ScanAcquisitions(
      ref.row_id, std::numeric_limits<int64_t>::min(), std::numeric_limits<int64_t>::max(), 1024,
      [&](std::vector<StoredAcquisition>& rows) -> absl::Status {
        for (const StoredAcquisition& row : rows) {
          GTB_ASSIGN_OR_RETURN(v1::Acquisition a,
                               ingestion::AcquisitionToProto(row, name, ref.stream.kind, true));
          SE3 T;
          if (a.has_pose()) {
            T = SE3Of(a.pose().pose());
          } else if (a.has_planar_pose()) {
            const auto& p = a.planar_pose();
            T.R = Eigen::AngleAxisd(p.theta_rad(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
            T.t = {p.x_m(), p.y_m(), 0};
          } else if (a.odometry().has_pose()) {
            // The gateway's integrated wheel odometry; counters alone give none.
            const auto& o = a.odometry();
            T.R = Eigen::AngleAxisd(o.theta_rad(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
            T.t = {o.x_m(), o.y_m(), 0};
          } else {
            continue;
          }
          // Two gateways recording one device: the first row of a stamp.
          if (!poses.empty() && row.device_time_ns <= poses.back().first) continue;
          poses.emplace_back(row.device_time_ns, T);
        }
        return absl::OkStatus();
      }));
  SE3 T_body_scanner;
  T_body_scanner.R = plan.T_body_scanner.topLeftCorner<3, 3>();
  T_body_scanner.t = plan.T_body_scanner.topRightCorner<3, 1>();
  for (size_t k = 0; k < plan.rows.size(); ++k) {
    const int64_t t = plan.rows[k].device_time_ns;
    auto after = std::lower_bound(poses.begin(), poses.end(), t,
                                  [](const auto& pose, int64_t stamp) { return pose.first < stamp; });
    std::optional<SE3> T_world_body;
    if (after != poses.end() && after->first == t) {
      T_world_body = after->second;
    } else if (after != poses.begin() && after != poses.end()) {
      const auto before = std::prev(after);
      // Subtraction in double: stamps far apart must not overflow int64.
      const double span = double(after->first) - double(before->first);
      if (span <= double(plan.pose_gap_ns)) {
        T_world_body = InterpolateSE3(before->second, after->second,
                                      (double(t) - double(before->first)) / span);
      }
    }
    if (!T_world_body) {
      return absl::FailedPreconditionError(
          StrCat("request.initial_poses: ", name, " has no poses around scan ",
                 plan.rows[k].seq, " (device time ", t, " ns) at most ", plan.pose_gap_ns,
                 " ns apart"));
    }
    out[k] = MatrixOf(*T_world_body * T_body_scanner);
  }
  return out;
}

double AngleDeg(const Eigen::Matrix<double, 6, 1>& r) {
  return r.head<3>().norm() * 180.0 / std::numbers::pi;
}

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// The stream `id` of the scans' dataset, created when absent.
absl::StatusOr<StreamRef> OutputStream(ingestion::IngestionStore& store, const Plan& plan,
                                       std::string_view id, StreamKind kind, int bits) {
  const std::string& dataset = plan.scans.stream.dataset_id;
  ingestion::Stream stream;
  stream.dataset_id = dataset;
  stream.id = std::string(id);
  stream.kind = kind;
  stream.device = "gtbench registration";
  stream.frame = plan.initial_poses ? plan.initial_poses->stream.frame
                                    : StrCat(plan.scans.stream.frame, " of the first scan");
  if (stream.frame.size() > 128) stream.frame = "world";
  if (kind == StreamKind::kPointCloud) {
    stream.cloud_encoding = CloudEncoding::kDraco;
    stream.quantization_bits = bits;
  }
  auto created = store.CreateStream(stream);
  if (!created.ok() && !absl::IsAlreadyExists(created.status())) return created.status();
  return store.GetStream(dataset, id);
}

// The acquisition `gateway` stored as number 0 of the scans' dataset's
// stream `id`, if the stream and it exist.
absl::StatusOr<std::optional<ingestion::StoredAcquisition>> StoredOutput(
    ingestion::IngestionStore& store, const Plan& plan, std::string_view id,
    std::string_view gateway) {
  auto stream = store.GetStream(plan.scans.stream.dataset_id, id);
  if (absl::IsNotFound(stream.status())) return std::nullopt;
  if (!stream.ok()) return stream.status();
  return store.FindAcquisition(stream->row_id, gateway, 0);
}

// Commits `batch` (the poses and the map: one transaction, so a crash or a
// cancel leaves both or neither). True when another worker, whose lease
// ran out under it, had stored the same first.
absl::StatusOr<bool> Publish(ingestion::IngestionStore& store, const StreamRef& pose_stream,
                             std::string_view gateway,
                             std::vector<ingestion::IncomingAcquisition> batch) {
  GTB_ASSIGN_OR_RETURN(const ingestion::CommitResult committed, store.CommitBatch(batch));
  if (committed.refusal.ok()) return false;
  GTB_ASSIGN_OR_RETURN(auto raced, store.FindAcquisition(pose_stream.row_id, gateway, 0));
  if (raced) return true;
  return committed.refusal;
}

}  // namespace

absl::Status CheckSequenceRequest(const v1::SequenceRegistrationRequest& request,
                                  const RegistrationJobDeps& deps) {
  return MakePlan(request, deps, "").status();
}

absl::StatusOr<v1::SequenceRegistrationResult> RunSequenceRegistration(
    const v1::SequenceRegistrationRequest& request, int64_t operation_id,
    const RegistrationJobDeps& deps, const RegistrationProgress& progress) {
  const std::string gateway = StrCat("registration.", operation_id);
  GTB_ASSIGN_OR_RETURN(Plan plan, MakePlan(request, deps, gateway));
  const std::string scans_name =
      ingestion::StreamName(plan.scans.stream.dataset_id, plan.scans.stream.id);
  GTB_ASSIGN_OR_RETURN(const std::vector<Eigen::Matrix4d> init, InitialPoses(plan, deps));

  const size_t n = plan.rows.size();
  std::vector<PointCloud> scans;
  scans.reserve(n);
  std::vector<size_t> points;  // per scan, after the voxel grid
  size_t total_points = 0;
  for (size_t k = 0; k < n; ++k) {
    GTB_RETURN_IF_ERROR(progress(0.15 * double(k) / double(n), StrCat("reading scan ", k)));
    const std::string where = StrCat(scans_name, " acquisition ", plan.rows[k].seq);
    GTB_ASSIGN_OR_RETURN(PointCloud scan, ingestion::ReadStoredCloud(deps.ingestion,
                                                                     plan.rows[k], where));
    if (plan.settings.voxel_m > 0) {
      GTB_ASSIGN_OR_RETURN(scan, VoxelGridDownsample(scan, plan.settings.voxel_m));
    }
    scan.intensities.clear();
    total_points += scan.size();
    if (total_points > kMaxSequencePoints) {
      return absl::ResourceExhaustedError(
          StrCat("request.scans: more than ", kMaxSequencePoints,
                 " points to register; set settings.voxel_m or narrow the window"));
    }
    points.push_back(scan.size());
    scans.push_back(std::move(scan));
  }

  const auto start = std::chrono::steady_clock::now();
  SequenceOptions options = plan.sequence;
  options.progress = [&](double done, std::string_view stage) {
    return progress(0.15 + 0.7 * done, stage);
  };
  auto registered = RegisterSequence(std::move(scans), init, options);
  if (!registered.ok()) {
    if (absl::IsCancelled(registered.status()) || absl::IsAborted(registered.status())) {
      return registered.status();
    }
    return absl::FailedPreconditionError(
        StrCat(scans_name, ": ", registered.status().message()));
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const SequenceResult& sequence = *registered;

  v1::SequenceRegistrationResult result;
  result.set_seconds(seconds);
  for (size_t k = 0; k < n; ++k) {
    v1::ScanPose* s = result.add_scans();
    s->set_sequence_number(static_cast<uint64_t>(plan.rows[k].seq));
    s->set_gateway(plan.rows[k].gateway);
    s->set_device_time_ns(plan.rows[k].device_time_ns);
    s->set_points(points[k]);
    *s->mutable_initial() = PoseFromTransform(init[k]);
    *s->mutable_sequential() = PoseFromTransform(sequence.sequential[k]);
    *s->mutable_optimized() = PoseFromTransform(sequence.optimized[k]);
  }
  for (const PairOutcome& pair : sequence.pairs) {
    v1::PairReport* p = result.add_pairs();
    p->set_i(static_cast<int32_t>(pair.i));
    p->set_j(static_cast<int32_t>(pair.j));
    p->set_consecutive(pair.consecutive);
    p->set_converged(pair.converged);
    p->set_iterations(pair.iterations);
    p->set_fitness(pair.fitness);
    p->set_inlier_rmse(pair.inlier_rmse);
    p->set_used(pair.used);
    PoseEdge edge;
    edge.i = pair.i;
    edge.j = pair.j;
    edge.T_i_j = pair.T_i_j;
    const auto before = EdgeResidual(sequence.sequential, edge);
    const auto after = EdgeResidual(sequence.optimized, edge);
    p->set_residual_sequential_m(before.tail<3>().norm());
    p->set_residual_sequential_deg(AngleDeg(before));
    p->set_residual_optimized_m(after.tail<3>().norm());
    p->set_residual_optimized_deg(AngleDeg(after));
  }

  const std::string& dataset = plan.scans.stream.dataset_id;
  const bool with_map = !request.map_stream().empty();
  result.set_pose_stream(ingestion::StreamName(dataset, request.pose_stream()));
  if (with_map) result.set_map_stream(ingestion::StreamName(dataset, request.map_stream()));

  // A re-run of this operation (a worker restarted after storing) finds
  // its outputs and answers from them, without building the map again.
  GTB_ASSIGN_OR_RETURN(const auto stored_poses,
                       StoredOutput(deps.ingestion, plan, request.pose_stream(), gateway));
  std::optional<ingestion::StoredAcquisition> stored_map;
  if (with_map) {
    GTB_ASSIGN_OR_RETURN(stored_map,
                         StoredOutput(deps.ingestion, plan, request.map_stream(), gateway));
  }
  if (stored_poses && (!with_map || stored_map)) {
    if (with_map) result.set_map_points(static_cast<uint64_t>(stored_map->point_count));
    result.set_already_published(true);
    return result;
  }

  // The map first: a cancel while it is built leaves nothing stored.
  PointCloud cloud;
  if (with_map) {
    MapBuilder map(request.map_voxel_m(), kMaxMapPoints);
    for (size_t k = 0; k < n; ++k) {
      GTB_RETURN_IF_ERROR(progress(0.87 + 0.1 * double(k) / double(n),
                                   StrCat("moving scan ", k, " into the map")));
      const std::string where = StrCat(scans_name, " acquisition ", plan.rows[k].seq);
      GTB_ASSIGN_OR_RETURN(const PointCloud scan,
                           ingestion::ReadStoredCloud(deps.ingestion, plan.rows[k], where));
      auto added = map.Add(scan, sequence.optimized[k]);
      if (!added.ok()) return absl::FailedPreconditionError(StrCat("request.map_voxel_m: ",
                                                                   added.message()));
    }
    cloud = map.Build();
    result.set_map_points(cloud.size());
  }
  // The last point a cancel is heard: from here the outputs are one commit.
  GTB_RETURN_IF_ERROR(progress(0.98, with_map ? "storing the poses and the map"
                                              : "storing the poses"));
  GTB_ASSIGN_OR_RETURN(const StreamRef pose_stream,
                       OutputStream(deps.ingestion, plan, request.pose_stream(),
                                    StreamKind::kPose6Dof, 0));
  std::vector<ingestion::IncomingAcquisition> batch;
  const int64_t now = NowNs();
  for (size_t k = 0; k < n; ++k) {
    v1::Acquisition pose;
    *pose.mutable_pose()->mutable_pose() = PoseFromTransform(sequence.optimized[k]);
    GTB_ASSIGN_OR_RETURN(auto in, ingestion::PayloadAcquisition(pose_stream, gateway,
                                                                static_cast<int64_t>(k),
                                                                plan.rows[k].device_time_ns, now,
                                                                pose));
    batch.push_back(std::move(in));
  }
  if (with_map) {
    const int bits = request.map_quantization_bits() == 0 ? kDefaultMapBits
                                                          : request.map_quantization_bits();
    GTB_ASSIGN_OR_RETURN(const StreamRef map_stream,
                         OutputStream(deps.ingestion, plan, request.map_stream(),
                                      StreamKind::kPointCloud, bits));
    GTB_ASSIGN_OR_RETURN(auto in, ingestion::CloudAcquisition(map_stream, gateway, 0,
                                                              plan.rows[0].device_time_ns, now,
                                                              cloud));
    batch.push_back(std::move(in));
  }
  GTB_ASSIGN_OR_RETURN(const bool already,
                       Publish(deps.ingestion, pose_stream, gateway, std::move(batch)));
  result.set_already_published(already);
  return result;
}

}  // namespace gtbench::registration
