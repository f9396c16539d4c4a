// MLS smoothing and Poisson reconstruction on surfaces whose truth is known
// (a plane, a sphere), the mesh PLY file read back by hand, and the option
// and input checks.
#include "services/registration/surface.h"

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "common/pointcloud/formats.h"
#include "services/registration/filters.h"
#include "services/registration/triangle_mesh.h"
#include "tests/support/test_data.h"

namespace gtbench::registration {
namespace {

namespace fs = std::filesystem;

// n points spread evenly over a sphere (the Fibonacci lattice), with outward
// normals, the radius perturbed by N(0, noise_m).
PointCloud Sphere(int n, double radius_m, const Eigen::Vector3d& center, double noise_m,
                  unsigned seed = 3) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  PointCloud cloud;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1 - 2 * (i + 0.5) / n;
    const double r = std::sqrt(1 - z * z);
    const Eigen::Vector3d u(r * std::cos(golden * i), r * std::sin(golden * i), z);
    cloud.points.push_back(center + (radius_m + noise_m * noise(rng)) * u);
    cloud.normals.push_back(u);
  }
  return cloud;
}

double SphereRms(const PointCloud& cloud, double radius_m, const Eigen::Vector3d& center) {
  double sum = 0;
  for (const Eigen::Vector3d& p : cloud.points) {
    const double d = (p - center).norm() - radius_m;
    sum += d * d;
  }
  return std::sqrt(sum / static_cast<double>(cloud.size()));
}

// A 2 m x 2 m patch of z = 0 on a 0.04 m grid, z perturbed by N(0, 0.01).
PointCloud NoisyPlane() {
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.01);
  PointCloud cloud;
  for (int i = 0; i < 50; ++i) {
    for (int j = 0; j < 50; ++j) {
      cloud.points.emplace_back(0.04 * i, 0.04 * j, noise(rng));
      cloud.intensities.push_back(static_cast<float>(i * 50 + j));
    }
  }
  return cloud;
}

double PlaneRms(const PointCloud& cloud) {
  double sum = 0;
  for (const Eigen::Vector3d& p : cloud.points) sum += p.z() * p.z();
  return std::sqrt(sum / static_cast<double>(cloud.size()));
}

TEST(SmoothMlsTest, PullsANoisyPlaneOntoThePlane) {
  const PointCloud noisy = NoisyPlane();
  MlsOptions options;
  options.search_radius_m = 0.2;
  options.viewpoint = Eigen::Vector3d(1, 1, 5);
  const absl::StatusOr<PointCloud> smoothed = SmoothMls(noisy, options);
  ASSERT_TRUE(smoothed.ok()) << smoothed.status();
  ASSERT_EQ(smoothed->size(), noisy.size());  // every point has neighbours
  const double before = PlaneRms(noisy);
  const double after = PlaneRms(*smoothed);
  EXPECT_NEAR(before, 0.01, 0.001);
  // Measured: 0.0101 -> 0.0029 (3.4x); the edges of the patch fit worst.
  EXPECT_LT(after, before / 3) << before << " -> " << after;
  ASSERT_TRUE(smoothed->has_normals());
  ASSERT_EQ(smoothed->intensities.size(), smoothed->size());
  double worst_inner = 1, worst = 1;
  for (size_t i = 0; i < smoothed->size(); ++i) {
    EXPECT_NEAR(smoothed->normals[i].norm(), 1.0, 1e-6);
    const Eigen::Vector3d& p = smoothed->points[i];
    worst = std::min(worst, smoothed->normals[i].z());  // up, towards the viewpoint
    // A fit whose neighbourhood is cut by the patch's edge tilts the most.
    if (p.head<2>().minCoeff() > 0.2 && p.head<2>().maxCoeff() < 1.76) {
      worst_inner = std::min(worst_inner, smoothed->normals[i].z());
    }
  }
  EXPECT_GT(worst_inner, 0.99);
  EXPECT_GT(worst, 0.9);
  std::cerr << "plane: rms " << before << " -> " << after << ", worst normal z " << worst_inner
            << " inside, " << worst << " at the edges\n";
  // Intensities follow their points: MLS moves a point by millimetres only.
  for (size_t i = 0; i < smoothed->size(); i += 97) {
    const int source = static_cast<int>(smoothed->intensities[i]);
    const Eigen::Vector3d p0 = noisy.points[static_cast<size_t>(source)];
    EXPECT_LT((smoothed->points[i] - p0).head<2>().norm(), 0.02) << i;
  }
}

TEST(SmoothMlsTest, ReducesTheRadialErrorOfANoisySphere) {
  const Eigen::Vector3d center(0.5, -1.0, 2.0);
  PointCloud noisy = Sphere(4000, 1.0, center, 0.01);
  noisy.normals.clear();
  MlsOptions options;
  options.search_radius_m = 0.2;
  options.polynomial_order = 2;
  options.threads = 2;
  options.viewpoint = center;  // normals point inwards, towards the centre
  const absl::StatusOr<PointCloud> smoothed = SmoothMls(noisy, options);
  ASSERT_TRUE(smoothed.ok()) << smoothed.status();
  ASSERT_EQ(smoothed->size(), noisy.size());
  const double before = SphereRms(noisy, 1.0, center);
  const double after = SphereRms(*smoothed, 1.0, center);
  // Measured: 0.0100 -> 0.0032 (3.2x).
  EXPECT_LT(after, before / 2.5) << before << " -> " << after;
  std::cerr << "sphere: rms " << before << " -> " << after << "\n";
  for (size_t i = 0; i < smoothed->size(); ++i) {
    const Eigen::Vector3d inward = (center - smoothed->points[i]).normalized();
    EXPECT_GT(smoothed->normals[i].dot(inward), 0.98) << i;
  }
}

TEST(SmoothMlsTest, RejectsBadOptionsAndInput) {
  const PointCloud plane = NoisyPlane();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const double radius : {0.0, -0.1, nan, double{INFINITY}}) {
    MlsOptions options;
    options.search_radius_m = radius;
    const absl::StatusOr<PointCloud> r = SmoothMls(plane, options);
    ASSERT_FALSE(r.ok()) << radius;
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(r.status().message().find("radius"), std::string::npos) << r.status();
  }
  for (const int order : {-1, 6}) {
    MlsOptions options;
    options.search_radius_m = 0.1;
    options.polynomial_order = order;
    EXPECT_EQ(SmoothMls(plane, options).status().code(), absl::StatusCode::kInvalidArgument);
  }
  MlsOptions options;
  options.search_radius_m = 0.1;
  options.threads = 0;
  EXPECT_FALSE(SmoothMls(plane, options).ok());
  options.threads = 1;
  EXPECT_EQ(SmoothMls(PointCloud{}, options).status().code(), absl::StatusCode::kInvalidArgument);
  PointCloud bad = plane;
  bad.points[7].y() = nan;
  const absl::StatusOr<PointCloud> r = SmoothMls(bad, options);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("point 7"), std::string::npos) << r.status();
  bad.points[7].y() = 1e300;  // finite, but not as a float
  EXPECT_EQ(SmoothMls(bad, options).status().code(), absl::StatusCode::kInvalidArgument);
  // Points 1 m apart and a 0.1 m radius: no fit anywhere.
  PointCloud sparse;
  for (int i = 0; i < 10; ++i) sparse.points.emplace_back(i, 0, 0);
  EXPECT_EQ(SmoothMls(sparse, options).status().code(), absl::StatusCode::kFailedPrecondition);
}

// Each undirected edge -> how many faces use it.
std::map<std::pair<uint32_t, uint32_t>, int> EdgeUse(const TriangleMesh& mesh) {
  std::map<std::pair<uint32_t, uint32_t>, int> use;
  for (const auto& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = f[static_cast<size_t>(k)], b = f[static_cast<size_t>((k + 1) % 3)];
      ++use[{std::min(a, b), std::max(a, b)}];
    }
  }
  return use;
}

// Signed volume by the divergence theorem: positive when faces wind
// counter-clockwise seen from outside.
double SignedVolume(const TriangleMesh& mesh) {
  double v = 0;
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[f[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[f[2]].cast<double>();
    v += a.dot(b.cross(c)) / 6;
  }
  return v;
}

TEST(ReconstructPoissonTest, ASampledSphereGivesAClosedSphere) {
  const Eigen::Vector3d center(1.0, 2.0, -0.5);
  const double radius = 0.8;
  const PointCloud sphere = Sphere(5000, radius, center, 0.0);
  PoissonOptions options;
  options.depth = 6;
  const absl::StatusOr<TriangleMesh> mesh = ReconstructPoisson(sphere, options);
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  ASSERT_GT(mesh->faces.size(), 1000u);
  double worst = 0;
  for (const Eigen::Vector3f& v : mesh->vertices) {
    worst = std::max(worst, std::abs((v.cast<double>() - center).norm() - radius));
  }
  // Depth 6 over 1.1 x 1.6 m: cells of 2.75 cm; measured worst 0.66 mm.
  EXPECT_LT(worst, 0.01) << worst;
  std::cerr << "poisson sphere: " << mesh->vertices.size() << " vertices, worst radial " << worst
            << ", volume " << SignedVolume(*mesh) << "\n";
  // Closed: every edge borders exactly two faces.
  int open_edges = 0;
  for (const auto& [edge, count] : EdgeUse(*mesh)) open_edges += count != 2;
  EXPECT_EQ(open_edges, 0);
  // Volume of the ball (4/3 pi r^3 = 2.1447), positive: outward normals make
  // counter-clockwise faces.
  const double volume = SignedVolume(*mesh);
  EXPECT_NEAR(volume, 4.0 / 3.0 * M_PI * radius * radius * radius, 0.01 * 2.1447) << volume;
}

TEST(ReconstructPoissonTest, EstimatesNormalsTowardsTheViewpointWhenMissing) {
  const Eigen::Vector3d center(0, 0, 0);
  PointCloud sphere = Sphere(5000, 1.0, center, 0.0);
  sphere.normals.clear();
  PoissonOptions options;
  options.depth = 6;
  // Seen from the centre every normal points inwards: the same sphere, its
  // faces wound the other way.
  options.viewpoint = center;
  const absl::StatusOr<TriangleMesh> mesh = ReconstructPoisson(sphere, options);
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  double worst = 0;
  for (const Eigen::Vector3f& v : mesh->vertices) {
    worst = std::max(worst, std::abs(v.cast<double>().norm() - 1.0));
  }
  EXPECT_LT(worst, 0.03) << worst;
  EXPECT_NEAR(std::abs(SignedVolume(*mesh)), 4.0 / 3.0 * M_PI, 0.03 * 4.18879);
}

TEST(ReconstructPoissonTest, RejectsBadOptionsAndInput) {
  const PointCloud sphere = Sphere(500, 1.0, Eigen::Vector3d::Zero(), 0.0);
  auto code = [&](const PoissonOptions& o, const PointCloud& c) {
    return ReconstructPoisson(c, o).status().code();
  };
  const auto kBad = absl::StatusCode::kInvalidArgument;
  for (const int depth : {0, 13, -1}) {
    PoissonOptions o;
    o.depth = depth;
    EXPECT_EQ(code(o, sphere), kBad) << depth;
  }
  for (const double w : {-1.0, std::numeric_limits<double>::quiet_NaN(), double{INFINITY}}) {
    PoissonOptions o;
    o.point_weight = w;
    EXPECT_EQ(code(o, sphere), kBad) << w;
  }
  PoissonOptions o;
  o.samples_per_node = 0.5;
  EXPECT_EQ(code(o, sphere), kBad);
  o = {};
  o.scale = 0.9;
  EXPECT_EQ(code(o, sphere), kBad);
  o = {};
  o.normals_k = 2;
  EXPECT_EQ(code(o, sphere), kBad);
  o = {};
  o.viewpoint.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(code(o, sphere), kBad);
  o = {};
  EXPECT_EQ(code(o, PointCloud{}), kBad);
  PointCloud two;
  two.points = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0)};
  EXPECT_EQ(code(o, two), kBad);
  PointCloud same;
  same.points.assign(10, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(code(o, same), kBad);
  PointCloud zero_normal = sphere;
  zero_normal.normals[5].setZero();
  const absl::StatusOr<TriangleMesh> r = ReconstructPoisson(zero_normal, o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("normal 5"), std::string::npos) << r.status();
  PointCloud nan_point = sphere;
  nan_point.points[3].z() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(code(o, nan_point), kBad);
}

TEST(ReconstructPoissonTest, ShallowDepthsStayValid) {
  const PointCloud sphere = Sphere(2000, 1.0, Eigen::Vector3d::Zero(), 0.0);
  for (const int depth : {1, 2, 3, 4, 5}) {
    PoissonOptions o;
    o.depth = depth;
    const absl::StatusOr<TriangleMesh> mesh = ReconstructPoisson(sphere, o);
    ASSERT_TRUE(mesh.ok()) << depth << ": " << mesh.status();
    EXPECT_TRUE(ValidateTriangleMesh(*mesh).ok()) << depth;
  }
}

// A real room scan, thinned, smoothed, reconstructed: PCL's Poisson printf()s
// "Vertex pair not in list" on this one at depth 9, and none of it may reach
// stdout, where the commands print their JSON.
TEST(ReconstructPoissonTest, RoomScanLeavesStdoutClean) {
  GTB_REQUIRE_SHARED_DATA("scans/pcl_data_tutorials/room_scan1.pcd");
  absl::StatusOr<PointCloud> room = ReadPointCloudFile(
      gtbench::testing::SharedDataPath("scans/pcl_data_tutorials/room_scan1.pcd"));
  ASSERT_TRUE(room.ok()) << room.status();
  absl::StatusOr<PointCloud> thin = VoxelGridDownsample(*room, 0.05);
  ASSERT_TRUE(thin.ok());
  MlsOptions mls;
  mls.search_radius_m = 0.2;
  PoissonOptions poisson;
  poisson.depth = 9;
  ::testing::internal::CaptureStdout();
  const absl::StatusOr<PointCloud> smooth = SmoothMls(*thin, mls);
  absl::StatusOr<TriangleMesh> mesh = absl::UnknownError("not run");
  if (smooth.ok()) mesh = ReconstructPoisson(*smooth, poisson);
  const std::string printed = ::testing::internal::GetCapturedStdout();
  ASSERT_TRUE(smooth.ok()) << smooth.status();
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  EXPECT_EQ(printed, "");
  // Measured: 27906 -> 27310 points (the rest lack 3 neighbours in 0.2 m),
  // 71614 vertices, 143130 faces.
  EXPECT_GT(smooth->size(), thin->size() * 9 / 10);
  EXPECT_GT(mesh->faces.size(), 50000u);
  EXPECT_TRUE(ValidateTriangleMesh(*mesh).ok());
}

// The hand parser: header lines up to end_header, then the binary body.
struct ParsedPly {
  std::vector<std::string> header;
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::array<int32_t, 3>> faces;
  bool ok = false;
};

ParsedPly ParseMeshPly(const std::string& bytes, size_t vertices, size_t faces) {
  ParsedPly out;
  size_t pos = 0;
  while (true) {
    const size_t nl = bytes.find('\n', pos);
    if (nl == std::string::npos) return out;
    out.header.push_back(bytes.substr(pos, nl - pos));
    pos = nl + 1;
    if (out.header.back() == "end_header") break;
  }
  if (bytes.size() != pos + vertices * 12 + faces * 13) return out;
  for (size_t i = 0; i < vertices; ++i, pos += 12) {
    Eigen::Vector3f v;
    std::memcpy(v.data(), bytes.data() + pos, 12);
    out.vertices.push_back(v);
  }
  for (size_t i = 0; i < faces; ++i, pos += 13) {
    if (bytes[pos] != 3) return out;
    std::array<int32_t, 3> f;
    std::memcpy(f.data(), bytes.data() + pos + 1, 12);
    out.faces.push_back(f);
  }
  out.ok = true;
  return out;
}

TEST(TriangleMeshTest, WritesBinaryPlyThatReadsBack) {
  TriangleMesh tetra;
  tetra.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1.5f}};
  tetra.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  const fs::path dir = fs::temp_directory_path() / ("gtb_mesh_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path path = dir / "tetra.ply";
  ASSERT_TRUE(WriteMeshPlyBinary(tetra, path).ok());
  EXPECT_FALSE(fs::exists(dir / "tetra.ply.part"));
  const absl::StatusOr<std::string> bytes = ReadFileBytes(path);
  ASSERT_TRUE(bytes.ok());
  const ParsedPly ply = ParseMeshPly(*bytes, 4, 4);
  ASSERT_TRUE(ply.ok);
  const std::vector<std::string> expected = {"ply",
                                             "format binary_little_endian 1.0",
                                             "comment gtbench reconstruct",
                                             "element vertex 4",
                                             "property float x",
                                             "property float y",
                                             "property float z",
                                             "element face 4",
                                             "property list uchar int vertex_indices",
                                             "end_header"};
  EXPECT_EQ(ply.header, expected);
  EXPECT_EQ(ply.vertices[3], Eigen::Vector3f(0, 0, 1.5f));
  EXPECT_EQ(ply.faces[3], (std::array<int32_t, 3>{1, 2, 3}));
  EXPECT_NEAR(SignedVolume(tetra), 1.5 / 6, 1e-7);  // the test's winding is outward
  // Our cloud reader takes the vertices and skips the face element.
  const absl::StatusOr<PointCloud> cloud = ParsePly(*bytes, "tetra.ply");
  ASSERT_TRUE(cloud.ok()) << cloud.status();
  ASSERT_EQ(cloud->size(), 4u);
  EXPECT_EQ(cloud->points[1], Eigen::Vector3d(1, 0, 0));

  // A face naming a missing vertex: an error, and no file (not even .part).
  TriangleMesh broken = tetra;
  broken.faces.push_back({0, 1, 4});
  const fs::path bad = dir / "broken.ply";
  const absl::Status status = WriteMeshPlyBinary(broken, bad);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.message().find("face 4"), std::string::npos) << status;
  EXPECT_FALSE(fs::exists(bad));
  EXPECT_FALSE(fs::exists(dir / "broken.ply.part"));
  broken = tetra;
  broken.vertices[0].x() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(WriteMeshPlyBinary(broken, bad).ok());
  // An unwritable place.
  EXPECT_FALSE(WriteMeshPlyBinary(tetra, dir / "no_such_dir" / "x.ply").ok());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gtbench::registration
