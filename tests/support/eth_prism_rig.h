// The ETH rig's prism triangle (534.4, 503.5 and 412.5 mm between p0-p1,
// p1-p2, p2-p0) placed so that its prism frame (services/fusion/prism_pose.h)
// is the identity: tests that simulate prism readings of a body use it as
// the body frame.
#pragma once

#include <array>
#include <cmath>

#include <Eigen/Core>

namespace gtbench::testing {

inline std::array<Eigen::Vector3d, 3> EthRigPrisms() {
  const double d01 = 0.5344, d12 = 0.5035, d20 = 0.4125;
  // p1 at the origin, p2 along +y, p0 in the xy plane at -x (so v_z is +z).
  const double y = (d01 * d01 - d20 * d20 + d12 * d12) / (2 * d12);
  std::array<Eigen::Vector3d, 3> p = {Eigen::Vector3d(-std::sqrt(d01 * d01 - y * y), y, 0),
                                      Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, d12, 0)};
  const Eigen::Vector3d centroid = (p[0] + p[1] + p[2]) / 3;
  for (auto& q : p) q -= centroid;
  return p;
}

}  // namespace gtbench::testing
