// RegisterPair: each side inline or a stored scan, then the pair path the
// CLI's `register pair` runs.
#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"
#include "services/ingestion/stored_acquisitions.h"
#include "services/registration/service/registration_job.h"
#include "services/registration/service/registration_proto.h"

namespace gtbench::registration {
namespace {

absl::StatusOr<PointCloud> CloudOf(const v1::CloudSource& source, std::string_view field,
                                   const RegistrationJobDeps& deps, ReadAccess access) {
  switch (source.cloud_case()) {
    case v1::CloudSource::kInlineCloud:
      return InlineCloudFromProto(source.inline_cloud(), StrCat(field, ".inline_cloud"));
    case v1::CloudSource::kStored: {
      const v1::StoredScan& scan = source.stored();
      const std::string where = StrCat(field, ".stored");
      GTB_ASSIGN_OR_RETURN(ingestion::StreamRef stream,
                           FindStream(deps.ingestion, scan.stream(), StrCat(where, ".stream"),
                                      {ingestion::StreamKind::kPointCloud}, access));
      GTB_ASSIGN_OR_RETURN(ingestion::StoredAcquisition row,
                           FindScan(deps.ingestion, stream, scan.sequence_number(),
                                    scan.gateway(), where));
      if (row.point_count > kMaxCloudPoints) {
        return absl::ResourceExhaustedError(
            StrCat(where, ": ", row.point_count, " points; a pair registers at most ",
                   kMaxCloudPoints, " per cloud"));
      }
      return ingestion::ReadStoredCloud(deps.ingestion, row,
                                        StrCat(scan.stream(), " acquisition ", row.seq));
    }
    case v1::CloudSource::CLOUD_NOT_SET: break;
  }
  return absl::InvalidArgumentError(StrCat(field, ": give inline_cloud or stored"));
}

}  // namespace

absl::StatusOr<v1::PairRegistration> RegisterPair(const v1::RegisterPairRequest& request,
                                                  const RegistrationJobDeps& deps,
                                                  ReadAccess access) {
  // Everything that needs no cloud is checked before any is read.
  GTB_ASSIGN_OR_RETURN(const PairSettings settings,
                       SettingsFromProto(request.settings(), deps.max_threads, "settings"));
  GTB_ASSIGN_OR_RETURN(const Eigen::Matrix4d T_init,
                       TransformFromProto(request.initial(), "initial"));
  GTB_ASSIGN_OR_RETURN(PointCloud source, CloudOf(request.source(), "source", deps, access));
  GTB_ASSIGN_OR_RETURN(PointCloud target, CloudOf(request.target(), "target", deps, access));
  auto report = RegisterClouds(std::move(source), std::move(target), T_init, settings);
  if (!report.ok()) {
    // The core's refusals (too few points, say) are about the input.
    if (absl::IsInternal(report.status())) return report.status();
    return absl::InvalidArgumentError(report.status().message());
  }
  return PairReportToProto(*report);
}

}  // namespace gtbench::registration
