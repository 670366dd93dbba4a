#include "sim/world_def.h"

namespace mrsim::sim {

Eigen::Isometry3d ToIsometry(const PoseDef& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = pose.xyz_m;
  X.linear() = (Eigen::AngleAxisd(pose.rpy_rad.z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pose.rpy_rad.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(pose.rpy_rad.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return X;
}

const char* ShapeKindName(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::kBox: return "box";
    case ShapeKind::kCylinder: return "cylinder";
    case ShapeKind::kSphere: return "sphere";
    case ShapeKind::kMesh: return "mesh";
  }
  return "?";
}

}  // namespace mrsim::sim
