#include "services/registration/triangle_mesh.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <system_error>

#include "common/status/status_macros.h"
#include "common/strings/str_cat.h"

namespace gtbench::registration {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the PLY writer copies float and int32 bytes as they lie in memory");

template <typename T>
void AppendBytes(const T& value, std::string* out) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out->append(bytes, sizeof(T));
}

}  // namespace

absl::Status ValidateTriangleMesh(const TriangleMesh& mesh) {
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    if (!mesh.vertices[i].allFinite()) {
      return absl::InvalidArgumentError(StrCat("mesh vertex ", i, " is not finite"));
    }
  }
  // PLY's `int` indices: a mesh beyond 2^31 - 1 vertices cannot be written.
  if (mesh.vertices.size() > 0x7fffffffu) {
    return absl::InvalidArgumentError(
        StrCat("mesh has ", mesh.vertices.size(), " vertices, more than PLY's int indices hold"));
  }
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    for (const uint32_t v : mesh.faces[f]) {
      if (v >= mesh.vertices.size()) {
        return absl::InvalidArgumentError(
            StrCat("mesh face ", f, " names vertex ", v, " of ", mesh.vertices.size()));
      }
    }
  }
  return absl::OkStatus();
}

std::string EncodeMeshPlyBinary(const TriangleMesh& mesh) {
  std::string out = StrCat(
      "ply\nformat binary_little_endian 1.0\ncomment gtbench reconstruct\n", "element vertex ",
      mesh.vertices.size(), "\nproperty float x\nproperty float y\nproperty float z\n",
      "element face ", mesh.faces.size(), "\nproperty list uchar int vertex_indices\nend_header\n");
  out.reserve(out.size() + mesh.vertices.size() * 12 + mesh.faces.size() * 13);
  for (const Eigen::Vector3f& v : mesh.vertices) {
    for (int a = 0; a < 3; ++a) AppendBytes(v[a], &out);
  }
  for (const std::array<uint32_t, 3>& face : mesh.faces) {
    out.push_back(static_cast<char>(3));
    for (const uint32_t v : face) AppendBytes(static_cast<int32_t>(v), &out);
  }
  return out;
}

absl::Status WriteMeshPlyBinary(const TriangleMesh& mesh, const std::filesystem::path& path) {
  GTB_RETURN_IF_ERROR(ValidateTriangleMesh(mesh));
  const std::string bytes = EncodeMeshPlyBinary(mesh);
  std::filesystem::path part = path;
  part += ".part";
  {
    std::ofstream out(part, std::ios::binary | std::ios::trunc);
    if (!out) return absl::PermissionDeniedError(StrCat(part.string(), ": cannot create"));
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(part, ignored);
      return absl::DataLossError(StrCat(part.string(), ": write failed"));
    }
  }
  std::error_code ec;
  std::filesystem::rename(part, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(part, ignored);
    return absl::PermissionDeniedError(
        StrCat("cannot rename ", part.string(), " to ", path.string(), ": ", ec.message()));
  }
  return absl::OkStatus();
}

}  // namespace gtbench::registration
