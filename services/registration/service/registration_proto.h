// Conversions between registration.proto and the registration core, with
// the checks a request passes before any cloud is read: every number finite
// and in range, every refusal naming its field
// ("settings.max_correspondence_distance_m[1]: ..."). Protobuf only.
#pragma once

#include <string_view>

#include "absl/status/statusor.h"
#include <Eigen/Core>

#include "common/pointcloud/point_cloud.h"
#include "gtbench/v1/common.pb.h"
#include "gtbench/v1/registration.pb.h"
#include "services/registration/register_pair_command.h"

namespace gtbench::registration {

// Limits of a request; the server's own thread cap comes in separately.
inline constexpr int kMaxPhases = 8;
inline constexpr int kMaxIterationsPerPhase = 1000;
inline constexpr uint64_t kMaxInlinePoints = (3u << 20) / 12;

// The settings as the core takes them; `field` ("settings",
// "request.settings") prefixes messages. Threads are capped at
// `max_threads` (>= 1), not refused above it.
absl::StatusOr<PairSettings> SettingsFromProto(const v1::RegistrationSettings& settings,
                                               int max_threads, std::string_view field);

// Identity when `transform` is unset (no numbers); else 16 numbers forming a
// rigid transform (CheckRigidTransform, 1e-6).
absl::StatusOr<Eigen::Matrix4d> TransformFromProto(const v1::Transform& transform,
                                                   std::string_view field);
v1::Transform TransformToProto(const Eigen::Matrix4d& T);
// Translation + unit quaternion (w >= 0) of a rigid transform.
v1::Pose PoseFromTransform(const Eigen::Matrix4d& T);

// The cloud of an InlineCloud: sizes agree, at most kMaxInlinePoints
// points, every coordinate finite.
absl::StatusOr<PointCloud> InlineCloudFromProto(const v1::InlineCloud& cloud,
                                                std::string_view field);

v1::PairRegistration PairReportToProto(const RegisterPairReport& report);

}  // namespace gtbench::registration
