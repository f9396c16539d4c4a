// A triangle mesh as the reconstruct command produces it (float vertices,
// indexed faces) and its binary PLY file, the form MeshLab, CloudCompare and
// Open3D read. No PCL, so tests and commands handle meshes cheaply.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include <Eigen/Core>

namespace gtbench::registration {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::array<uint32_t, 3>> faces;  // indices into vertices, counter-clockwise
};

// OK when every face index is below vertices.size() and every vertex is
// finite; else INVALID_ARGUMENT naming the first bad face or vertex.
absl::Status ValidateTriangleMesh(const TriangleMesh& mesh);

// binary_little_endian 1.0: `element vertex N` (float x y z), then
// `element face M` (list uchar int vertex_indices; 3 per face).
std::string EncodeMeshPlyBinary(const TriangleMesh& mesh);

// Validates, writes `path`.part, then renames it onto `path`, so a reader
// never sees half a mesh and a failure leaves no file behind.
absl::Status WriteMeshPlyBinary(const TriangleMesh& mesh, const std::filesystem::path& path);

}  // namespace gtbench::registration
