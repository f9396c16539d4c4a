// Rotating-table scanning: a fixed scanner sees an object on a turntable at
// several table angles; each face is brought back into the table's frame and
// the faces are concatenated into one cloud (`gtbench assemble`).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include <Eigen/Core>

#include "common/pointcloud/point_cloud.h"

namespace gtbench::registration {

// One face: the cloud the scanner saw (scanner frame) when the table had
// turned angle_deg counter-clockwise about +z (looking down -z, i.e. from
// above) from its 0-degree pose.
struct TableFace {
  PointCloud cloud_scanner;
  double angle_deg = 0;
};

// The convention: the table axis is the scanner's z axis through
// table_center_scanner, so a point q of the object in the table frame
// (origin at the centre, axes the scanner's at 0 deg) is seen at
//   p_scanner = table_center + Rz(angle) q,
// and each face is mapped back by T_table_scanner = [Rz(-angle), -Rz(-angle) c].
Eigen::Matrix4d TableFromScanner(const Eigen::Vector3d& table_center_scanner, double angle_deg);

// Every face mapped by TableFromScanner (normals and covariances rotated
// too) and appended in the given order; an attribute survives only when
// every face has it. Needs >= 1 face, finite centre and angles.
absl::StatusOr<PointCloud> AssembleTableFaces(const std::vector<TableFace>& faces,
                                              const Eigen::Vector3d& table_center_scanner);

// "scan_090.ply:90" -> {path, 90}: the angle follows the last ':' so paths
// may contain ':'; it must be a finite number of degrees.
struct FaceSpec {
  std::string path;
  double angle_deg = 0;
};
absl::StatusOr<FaceSpec> ParseFaceSpec(std::string_view text);

}  // namespace gtbench::registration
