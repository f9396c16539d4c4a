#include "services/fusion/service/fusion_job.h"

#include <algorithm>
#include <limits>
#include <set>

#include "common/crypto/sha256.h"
#include "common/server/resource_name.h"
#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"
#include "common/time/clock.h"
#include "common/trajectory/packed.h"
#include "services/fusion/fuse.h"
#include "services/fusion/fuse_command.h"
#include "services/fusion/service/stream_sources.h"
#include "services/ingestion/ingestion_proto.h"

namespace gtbench::fusion {
namespace {

constexpr int kMaxSources = 64;
// What one fusion may hold in memory: ~20 M acquisitions (a few GB as
// protos) and as many smoother nodes at most.
constexpr int64_t kMaxAcquisitions = 20'000'000;
constexpr int64_t kMinOutputIntervalNs = 1'000'000;  // 1 kHz

struct ResolvedStream {
  std::string name;
  ingestion::StreamRef ref;
};

absl::StatusOr<ResolvedStream> Resolve(const FusionJobDeps& deps, std::string_view name,
                                       std::string_view field) {
  GTB_ASSIGN_OR_RETURN(auto ids, ingestion::ParseStreamName(name, field));
  auto ref = deps.ingestion.GetStream(ids.first, ids.second);
  if (!ref.ok()) return absl::Status(ref.status().code(), StrCat(field, ": ", ref.status().message()));
  return ResolvedStream{std::string(name), std::move(*ref)};
}

absl::Status CheckKind(const ResolvedStream& s, std::string_view field, bool validation) {
  using ingestion::StreamKind;
  const StreamKind kind = s.ref.stream.kind;
  const bool fusable = kind == StreamKind::kPose6Dof || kind == StreamKind::kPose3Dof ||
                       kind == StreamKind::kPrism || kind == StreamKind::kOdometry ||
                       kind == StreamKind::kPlanarScan;
  if (validation ? kind != StreamKind::kPose3Dof : !fusable) {
    return absl::InvalidArgumentError(
        StrCat(field, ": ", s.name, " is a ", ingestion::kStreamKinds.Name(kind), " stream; ",
               validation ? "validation reads pose-3dof streams"
                          : "fusion reads pose-6dof, pose-3dof, prism, planar-scan (GTlaser) and "
                            "odometry streams"));
  }
  return absl::OkStatus();
}

// The further streams of a source made of several (prism stations, GTlaser
// lasers), and the field that names them.
std::pair<const google::protobuf::RepeatedPtrField<std::string>*, std::string_view> MoreStreams(
    const v1::FusionSource& source, ingestion::StreamKind kind) {
  if (kind == ingestion::StreamKind::kPlanarScan) {
    return {&source.gtlaser().more_streams(), "gtlaser.more_streams"};
  }
  return {&source.prism_rig().more_streams(), "prism_rig.more_streams"};
}

absl::StatusOr<std::pair<std::string, std::string>> PublishTarget(const v1::FusionRequest& r) {
  GTB_ASSIGN_OR_RETURN(auto ids, ParseResourceName(r.publish_to(),
                                                   "benchmarks/{benchmark}/sequences/{sequence}",
                                                   "publish_to"));
  return std::make_pair(ids[0], ids[1]);
}

// The request's device-time span, [from, to).
std::pair<int64_t, int64_t> Span(const v1::FusionRequest& request) {
  return {request.from_device_ns() != 0 ? request.from_device_ns()
                                        : std::numeric_limits<int64_t>::min(),
          request.to_device_ns() != 0 ? request.to_device_ns()
                                      : std::numeric_limits<int64_t>::max()};
}

// `budget` counts down what this fusion may still read.
absl::StatusOr<std::vector<v1::Acquisition>> ReadStream(const FusionJobDeps& deps,
                                                        const ResolvedStream& s,
                                                        const v1::FusionRequest& request,
                                                        int64_t* budget) {
  std::vector<v1::Acquisition> out;
  const auto [from, to] = Span(request);
  GTB_RETURN_IF_ERROR(deps.ingestion.ScanAcquisitions(
      s.ref.row_id, from, to,
      4096, [&](std::vector<ingestion::StoredAcquisition>& batch) -> absl::Status {
        *budget -= static_cast<int64_t>(batch.size());
        if (*budget < 0) {
          return absl::ResourceExhaustedError(
              StrCat("more than ", kMaxAcquisitions,
                     " acquisitions in the sources: fuse a shorter span "
                     "(from_device_ns, to_device_ns)"));
        }
        for (const auto& stored : batch) {
          GTB_ASSIGN_OR_RETURN(v1::Acquisition a,
                               ingestion::AcquisitionToProto(stored, s.name, s.ref.stream.kind,
                                                             /*include_payload=*/true));
          out.push_back(std::move(a));
        }
        return absl::OkStatus();
      }));
  return out;
}

absl::StatusOr<std::vector<std::vector<v1::Acquisition>>> ReadMoreStreams(
    const FusionJobDeps& deps, const v1::FusionSource& source, ingestion::StreamKind kind,
    const v1::FusionRequest& request, int64_t* budget) {
  std::vector<std::vector<v1::Acquisition>> out;
  for (const std::string& name : *MoreStreams(source, kind).first) {
    GTB_ASSIGN_OR_RETURN(ResolvedStream m, Resolve(deps, name, "more_streams"));
    GTB_ASSIGN_OR_RETURN(std::vector<v1::Acquisition> read, ReadStream(deps, m, request, budget));
    out.push_back(std::move(read));
  }
  return out;
}

// The span the pose sources cover on the reference clock.
std::pair<int64_t, int64_t> PoseSpan(const FuseInputs& inputs) {
  int64_t lo = std::numeric_limits<int64_t>::max(), hi = std::numeric_limits<int64_t>::min();
  auto cover = [&](const auto& sources) {
    for (const auto& source : sources) {
      if (source.rows.empty()) continue;
      lo = std::min(lo, source.clock.ToReferenceNs(source.rows.front().stamp_ns));
      hi = std::max(hi, source.clock.ToReferenceNs(source.rows.back().stamp_ns));
    }
  };
  cover(inputs.pose3);
  cover(inputs.pose6);
  return {lo, hi};
}

}  // namespace

absl::Status CheckFusionRequest(const v1::FusionRequest& request, const FusionJobDeps& deps) {
  if (request.sources_size() == 0) return absl::InvalidArgumentError("sources: none given");
  if (request.sources_size() > kMaxSources) {
    return absl::InvalidArgumentError(StrCat("sources: at most ", kMaxSources));
  }
  std::set<std::string> names;
  int64_t acquisitions = 0;  // in all the streams named
  for (int i = 0; i < request.sources_size(); ++i) {
    const std::string field = StrCat("sources[", i, "].stream");
    GTB_ASSIGN_OR_RETURN(ResolvedStream s, Resolve(deps, request.sources(i).stream(), field));
    GTB_RETURN_IF_ERROR(CheckKind(s, field, /*validation=*/false));
    acquisitions += s.ref.stream.acquisition_count;
    const ingestion::StreamKind kind = s.ref.stream.kind;
    for (auto other : {ingestion::StreamKind::kPrism, ingestion::StreamKind::kPlanarScan}) {
      const auto [more, name] = MoreStreams(request.sources(i), other);
      if (!more->empty() && kind != other) {
        return absl::InvalidArgumentError(StrCat("sources[", i, "].", name, ": only for ",
                                                 ingestion::kStreamKinds.Name(other),
                                                 " sources"));
      }
    }
    const auto [more_ptr, more_name] = MoreStreams(request.sources(i), kind);
    const auto& more = *more_ptr;
    if (more.size() > 8) {
      return absl::InvalidArgumentError(StrCat("sources[", i, "].", more_name, ": at most 8"));
    }
    for (int k = 0; k < more.size(); ++k) {
      const std::string more_field = StrCat("sources[", i, "].", more_name, "[", k, "]");
      GTB_ASSIGN_OR_RETURN(ResolvedStream m, Resolve(deps, more[k], more_field));
      if (m.ref.stream.kind != kind) {
        return absl::InvalidArgumentError(StrCat(more_field, ": ", m.name, " is not a ",
                                                 ingestion::kStreamKinds.Name(kind), " stream"));
      }
      acquisitions += m.ref.stream.acquisition_count;
      if (!names.insert(more[k]).second) {
        return absl::InvalidArgumentError(StrCat(more_field, ": ", m.name, " is named twice"));
      }
    }
    if (!names.insert(request.sources(i).stream()).second) {
      return absl::InvalidArgumentError(StrCat(field, ": ", s.name, " is named twice"));
    }
  }
  if (request.has_validation()) {
    GTB_ASSIGN_OR_RETURN(ResolvedStream s,
                         Resolve(deps, request.validation().stream(), "validation.stream"));
    GTB_RETURN_IF_ERROR(CheckKind(s, "validation.stream", /*validation=*/true));
  }
  if (request.from_device_ns() == 0 && request.to_device_ns() == 0 &&
      acquisitions > kMaxAcquisitions) {
    return absl::ResourceExhaustedError(
        StrCat("sources: ", acquisitions, " acquisitions in all, more than one fusion reads (",
               kMaxAcquisitions, "): fuse a shorter span (from_device_ns, to_device_ns)"));
  }
  if (request.from_device_ns() != 0 && request.to_device_ns() != 0 &&
      request.to_device_ns() <= request.from_device_ns()) {
    return absl::InvalidArgumentError("to_device_ns: must be after from_device_ns");
  }
  const double gate = request.gate_probability();
  if (gate != 0 && !(gate > 0.5 && gate < 1)) {
    return absl::InvalidArgumentError("gate_probability: must be in (0.5, 1) (0 = 0.99)");
  }
  if (request.output_interval_ns() != 0 && request.output_interval_ns() < kMinOutputIntervalNs) {
    return absl::InvalidArgumentError("output_interval_ns: at least 1 ms (0 = every input stamp)");
  }
  if (!request.publish_to().empty()) {
    GTB_ASSIGN_OR_RETURN(auto target, PublishTarget(request));
    auto sequence = deps.scoring.GetSequence(target.first, target.second);
    if (!sequence.ok()) {
      return absl::Status(sequence.status().code(),
                          StrCat("publish_to: ", sequence.status().message()));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<v1::FusionResult> RunFusion(const v1::FusionRequest& request,
                                           const FusionJobDeps& deps,
                                           const FusionProgress& progress) {
  GTB_RETURN_IF_ERROR(CheckFusionRequest(request, deps));
  v1::FusionResult result;
  FuseInputs inputs;
  int64_t budget = kMaxAcquisitions;
  std::vector<v1::FusionSourceReport> extra_reports;
  const int n = request.sources_size();
  for (int i = 0; i < n; ++i) {
    const v1::FusionSource& source = request.sources(i);
    GTB_RETURN_IF_ERROR(progress(0.6 * i / n, StrCat("reading ", source.stream())));
    GTB_ASSIGN_OR_RETURN(ResolvedStream s,
                         Resolve(deps, source.stream(), StrCat("sources[", i, "].stream")));
    GTB_ASSIGN_OR_RETURN(std::vector<v1::Acquisition> acquisitions,
                         ReadStream(deps, s, request, &budget));
    if (acquisitions.size() < 2) {
      return absl::FailedPreconditionError(
          StrCat(source.stream(), ": ", acquisitions.size(),
                 " acquisition(s); a source needs at least two"));
    }
    switch (s.ref.stream.kind) {
      case ingestion::StreamKind::kPose6Dof: {
        GTB_ASSIGN_OR_RETURN(auto rows, Pose6Source(source, acquisitions));
        inputs.pose6.push_back(std::move(rows));
        break;
      }
      case ingestion::StreamKind::kPose3Dof: {
        GTB_ASSIGN_OR_RETURN(auto rows, Pose3Source(source, acquisitions));
        inputs.pose3.push_back(std::move(rows));
        break;
      }
      case ingestion::StreamKind::kOdometry: {
        GTB_ASSIGN_OR_RETURN(auto rows, WheelStreamSource(source, acquisitions));
        inputs.wheels.push_back(std::move(rows));
        break;
      }
      case ingestion::StreamKind::kPlanarScan: {
        GTB_ASSIGN_OR_RETURN(auto lasers, ReadMoreStreams(deps, source, s.ref.stream.kind,
                                                          request, &budget));
        lasers.insert(lasers.begin(), std::move(acquisitions));
        GTB_ASSIGN_OR_RETURN(GtLaserStreamResult laser, GtLaserSource(source, lasers));
        v1::FusionSourceReport report;
        report.set_stream(source.stream());
        report.set_gtlaser_frames(laser.frames);
        report.set_gtlaser_poses(laser.poses.rows.size());
        report.set_gtlaser_incomplete_frames(laser.incomplete_frames);
        for (const auto& [reason, count] : laser.failures) {
          (*report.mutable_gtlaser_failures())[reason] = count;
        }
        extra_reports.push_back(report);
        inputs.pose3.push_back(std::move(laser.poses));
        break;
      }
      case ingestion::StreamKind::kPrism: {
        GTB_ASSIGN_OR_RETURN(auto stations, ReadMoreStreams(deps, source, s.ref.stream.kind,
                                                            request, &budget));
        for (auto& station : stations) {
          for (v1::Acquisition& a : station) acquisitions.push_back(std::move(a));
        }
        std::stable_sort(acquisitions.begin(), acquisitions.end(),
                         [](const v1::Acquisition& a, const v1::Acquisition& b) {
                           return a.device_time_ns() < b.device_time_ns();
                         });
        GTB_ASSIGN_OR_RETURN(PrismStreamResult prisms, PrismSource(source, acquisitions));
        v1::FusionSourceReport report;
        report.set_stream(source.stream());
        report.set_triplets_accepted(prisms.report.accepted);
        report.set_triplets_reordered(prisms.report.reordered);
        report.set_triplets_rejected(prisms.report.rejected_distance +
                                     prisms.report.rejected_order);
        for (int k = 0; k < 3; ++k) {
          report.add_prism_distance_mean_m(prisms.report.mean_distance_m(k));
          report.add_prism_distance_std_m(prisms.report.std_distance_m(k));
        }
        extra_reports.push_back(report);
        inputs.pose6.push_back(std::move(prisms.poses));
        break;
      }
      default:
        return absl::InternalError("unreachable: stream kind checked above");
    }
  }
  if (request.has_validation()) {
    GTB_ASSIGN_OR_RETURN(ResolvedStream s,
                         Resolve(deps, request.validation().stream(), "validation.stream"));
    GTB_ASSIGN_OR_RETURN(std::vector<v1::Acquisition> acquisitions,
                         ReadStream(deps, s, request, &budget));
    v1::FusionSource validation = request.validation();
    // Validation rows need no covariance.
    validation.mutable_default_covariance()->Clear();
    for (int k = 0; k < 9; ++k) validation.mutable_default_covariance()->add_values(k % 4 == 0);
    GTB_ASSIGN_OR_RETURN(auto rows, Pose3Source(validation, acquisitions));
    for (const Pose3Row& row : rows.rows) {
      inputs.validation.push_back({rows.clock.ToReferenceNs(row.stamp_ns), row.x, row.y, row.theta});
    }
  }

  FuseSettings settings;
  settings.planar = request.planar();
  if (request.gate_probability() != 0) settings.gate_probability = request.gate_probability();
  if (request.estimate_clocks()) {
    GTB_RETURN_IF_ERROR(progress(0.6, "estimating clocks"));
    GTB_RETURN_IF_ERROR(EstimateClocks(&inputs, settings));
  }
  if (request.output_interval_ns() > 0) {
    const auto [lo, hi] = PoseSpan(inputs);
    if (lo <= hi) {
      const int64_t count = (hi - lo) / request.output_interval_ns() + 1;
      if (count > 20'000'000) {
        return absl::InvalidArgumentError(
            StrCat("output_interval_ns: ", count, " output poses over the span; at most 2e7"));
      }
      for (int64_t k = 0; k < count; ++k) {
        inputs.output_stamps_ns.push_back(lo + k * request.output_interval_ns());
      }
    }
  }
  GTB_RETURN_IF_ERROR(progress(0.65, "fusing"));
  FuseResult fused;
  GTB_ASSIGN_OR_RETURN(fused.output, FuseSources(inputs, settings));
  const FuseOutput& output = fused.output;
  GTB_RETURN_IF_ERROR(progress(0.9, "publishing"));

  result.set_poses(static_cast<int64_t>(output.poses.size()));
  result.set_covariance_dim(output.covariance_dim);
  result.set_report_json(FuseReportJson(fused));
  for (const SourceReport& s : output.report.sources) {
    v1::FusionSourceReport* report = result.add_sources();
    for (const auto& prism : extra_reports) {
      if (prism.stream() == s.name) *report = prism;
    }
    report->set_stream(s.name);
    report->set_kind(s.kind);
    report->set_rows(s.rows);
    report->set_rows_used(s.rows_used);
    report->set_rows_gated(s.rows_gated);
    report->set_clock_offset_ns(s.clock.offset_ns);
    report->set_clock_drift_ppm(s.clock.drift_ppm);
    report->set_latency_ns(s.clock.latency_ns);
    report->set_nis_mean(s.nis_mean);
  }
  if (request.publish_to().empty()) return result;

  GTB_ASSIGN_OR_RETURN(auto target, PublishTarget(request));
  const Trajectory trajectory = FusedTrajectory(output);
  GTB_ASSIGN_OR_RETURN(Sequence current, deps.scoring.GetSequence(target.first, target.second));
  result.set_sequence(request.publish_to());
  const PoseCovariances covariances = FusedCovariances(output);
  if (current.gt_sha256 == Sha256Hex(PackTrajectory(trajectory)) &&
      current.gt_covariance_sha256 == Sha256Hex(PackPoseCovariances(covariances))) {
    result.set_already_published(true);
    result.set_ground_truth_version(current.gt_version);
    return result;
  }
  GTB_ASSIGN_OR_RETURN(Sequence published,
                       deps.scoring.ReplaceGroundTruth(target.first, target.second, trajectory,
                                                       covariances, NowNs()));
  result.set_ground_truth_version(published.gt_version);
  if (deps.on_published) deps.on_published();
  return result;
}

}  // namespace gtbench::fusion
