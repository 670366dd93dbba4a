#pragma once
// Private to sim/: conversions between Eigen and Bullet (double build).
#include <btBulletDynamicsCommon.h>

#include <Eigen/Geometry>

// docs/dependencies.md: the float and double builds link alike; only one is right.
static_assert(sizeof(btScalar) == sizeof(double), "mrsim links bullet-float64: BT_USE_DOUBLE_PRECISION must be set");

namespace mrsim::sim::internal {

inline btVector3 ToBt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
inline Eigen::Vector3d FromBt(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }
inline btTransform ToBt(const Eigen::Isometry3d& X) {
  const Eigen::Matrix3d R = X.linear();
  const btMatrix3x3 m(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2));
  return btTransform(m, ToBt(Eigen::Vector3d(X.translation())));
}
inline Eigen::Isometry3d FromBt(const btTransform& T) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const btMatrix3x3& m = T.getBasis();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) X.linear()(i, j) = m[i][j];
  X.translation() = FromBt(T.getOrigin());
  return X;
}

}  // namespace mrsim::sim::internal
