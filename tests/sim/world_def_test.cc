#include "sim/world_def.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "planners/rng.h"

namespace mrsim::sim {
namespace {

constexpr double kPi = std::numbers::pi;

// R = Rz(yaw) Ry(pitch) Rx(roll) written out element by element.
Eigen::Matrix3d RpyMatrix(double roll, double pitch, double yaw) {
  const double cr = std::cos(roll), sr = std::sin(roll);
  const double cp = std::cos(pitch), sp = std::sin(pitch);
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  Eigen::Matrix3d R;
  R << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
      -sp, cp * sr, cp * cr;
  return R;
}

TEST(ToIsometry, DefaultPoseIsTheIdentity) {
  const Eigen::Isometry3d X = ToIsometry(PoseDef{});
  EXPECT_TRUE(X.matrix().isApprox(Eigen::Matrix4d::Identity(), 0));
}

TEST(ToIsometry, KeepsTheTranslation) {
  PoseDef p;
  p.xyz_m = Eigen::Vector3d(1.5, -2.0, 0.25);
  p.rpy_rad = Eigen::Vector3d(0.3, -0.2, 1.1);
  EXPECT_EQ(ToIsometry(p).translation(), p.xyz_m);
}

TEST(ToIsometry, YawAloneRotatesXTowardsY) {
  PoseDef p;
  p.rpy_rad = Eigen::Vector3d(0, 0, kPi / 2);
  const Eigen::Isometry3d X = ToIsometry(p);
  EXPECT_TRUE((X.linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-15));
  EXPECT_TRUE((X.linear() * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitZ(), 1e-15));
}

TEST(ToIsometry, RollAloneRotatesYTowardsZAndPitchAloneZTowardsX) {
  PoseDef roll, pitch;
  roll.rpy_rad = Eigen::Vector3d(kPi / 2, 0, 0);
  pitch.rpy_rad = Eigen::Vector3d(0, kPi / 2, 0);
  EXPECT_TRUE((ToIsometry(roll).linear() * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitZ(), 1e-15));
  EXPECT_TRUE((ToIsometry(pitch).linear() * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitX(), 1e-15));
}

TEST(ToIsometry, AppliesRollFirstThenPitchThenYawAboutFixedAxes) {
  // Roll 90 deg then yaw 90 deg: y -> z (roll) -> z (yaw); x -> x -> y.
  // The opposite order would send x to z.
  PoseDef p;
  p.rpy_rad = Eigen::Vector3d(kPi / 2, 0, kPi / 2);
  const Eigen::Matrix3d R = ToIsometry(p).linear();
  EXPECT_TRUE((R * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-15));
  EXPECT_TRUE((R * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitZ(), 1e-15));
}

TEST(ToIsometry, MatchesTheClosedFormRpyMatrixOnRandomAngles) {
  planners::Rng rng(7);
  for (int i = 0; i < 200; ++i) {
    PoseDef p;
    p.rpy_rad = Eigen::Vector3d(rng.Uniform(-kPi, kPi), rng.Uniform(-kPi / 2, kPi / 2), rng.Uniform(-kPi, kPi));
    p.xyz_m = Eigen::Vector3d(rng.Uniform(-5, 5), rng.Uniform(-5, 5), rng.Uniform(-5, 5));
    const Eigen::Isometry3d X = ToIsometry(p);
    const Eigen::Matrix3d R = RpyMatrix(p.rpy_rad.x(), p.rpy_rad.y(), p.rpy_rad.z());
    EXPECT_LT((X.linear() - R).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_NEAR(X.linear().determinant(), 1.0, 1e-14);
    // A point given in the object frame lands at translation + R * point.
    const Eigen::Vector3d q(0.3, -0.7, 1.9);
    EXPECT_LT(((X * q) - (p.xyz_m + R * q)).norm(), 1e-13);
  }
}

TEST(ShapeKindName, UsesTheWorldFileSpelling) {
  EXPECT_STREQ(ShapeKindName(ShapeKind::kBox), "box");
  EXPECT_STREQ(ShapeKindName(ShapeKind::kCylinder), "cylinder");
  EXPECT_STREQ(ShapeKindName(ShapeKind::kSphere), "sphere");
  EXPECT_STREQ(ShapeKindName(ShapeKind::kMesh), "mesh");
}

TEST(WorldDef, DefaultsAreAnEmptyTwoMetreArenaUnderEarthGravity) {
  const WorldDef w;
  EXPECT_EQ(w.name, "world");
  EXPECT_TRUE(w.source_file.empty());
  EXPECT_EQ(w.arena_min_m, Eigen::Vector2d(-1, -1));
  EXPECT_EQ(w.arena_max_m, Eigen::Vector2d(1, 1));
  EXPECT_EQ(w.gravity_mps2, Eigen::Vector3d(0, 0, -9.81));
  EXPECT_GT(w.dt_s, 0);
  EXPECT_DOUBLE_EQ(w.dt_s, 0.005);
  EXPECT_DOUBLE_EQ(w.ground_friction, 0.8);
  EXPECT_TRUE(w.obstacles.empty());
  EXPECT_TRUE(w.ugvs.empty());
  EXPECT_TRUE(w.uavs.empty());
  EXPECT_TRUE(w.threats.empty());
  EXPECT_FALSE(w.mission.start_m);
  EXPECT_FALSE(w.mission.goal_m);
  EXPECT_FALSE(w.mission.duration_s);
}

TEST(UgvDef, DefaultSpeedLimitsAreTable41) {
  const UgvDef u;
  EXPECT_EQ(u.type, 1);
  EXPECT_DOUBLE_EQ(u.v_max_mps, 0.13);            // 13 cm/s
  EXPECT_NEAR(u.w_max_radps, 135.0 * kPi / 180.0, 1e-15);  // 135 deg/s
}

TEST(ObstacleDef, DefaultsToAUnitBoxAtTheOrigin) {
  const ObstacleDef o;
  EXPECT_EQ(o.shape, ShapeKind::kBox);
  EXPECT_EQ(o.box_size_m, Eigen::Vector3d::Ones());
  EXPECT_TRUE(o.X_WS.matrix().isApprox(Eigen::Matrix4d::Identity(), 0));
  EXPECT_EQ(o.mesh_scale, Eigen::Vector3d::Ones());
  EXPECT_GT(o.radius_m, 0);
  EXPECT_GT(o.length_m, 0);
}

TEST(UavDef, DefaultsFlyALoopAtOneMetre) {
  const UavDef u;
  EXPECT_DOUBLE_EQ(u.altitude_m, 1.0);
  EXPECT_GT(u.speed_mps, 0);
  EXPECT_TRUE(u.loop);
  EXPECT_TRUE(u.waypoints_m.empty());
}

TEST(EngagementDef, DefaultKillTablesAreSpecTables21And22) {
  const EngagementDef e;
  // docs/decisions.md: rows U1..U3 x columns T1..T3, and T1..T3 x U1..U3.
  const double ugv[3][3] = {{0.8, 0, 0}, {0.8, 0.8, 0}, {0.8, 0.8, 0.8}};
  const double threat[3][3] = {{0.5, 0, 0}, {0.5, 0.5, 0}, {0, 0.5, 0.5}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      EXPECT_DOUBLE_EQ(e.ugv_kill[i][j], ugv[i][j]) << i << j;
      EXPECT_DOUBLE_EQ(e.threat_kill[i][j], threat[i][j]) << i << j;
    }
}

TEST(EngagementDef, DefaultCooldownsAreTable23AndType3ReachesFurthest) {
  const EngagementDef e;
  const double cooldown[3] = {5.0, 3.0, 8.0};
  for (int k = 0; k < 3; ++k) {
    EXPECT_DOUBLE_EQ(e.ugv_types[k].cooldown_s, cooldown[k]);
    EXPECT_DOUBLE_EQ(e.threat_types[k].cooldown_s, cooldown[k]);
    EXPECT_GT(e.ugv_types[k].attack_range_m, 0);
  }
  EXPECT_LT(e.ugv_types[0].attack_range_m, e.ugv_types[1].attack_range_m);
  EXPECT_LT(e.ugv_types[1].attack_range_m, e.ugv_types[2].attack_range_m);
}

TEST(MissionDef, DefaultEngagementIsTheSpecModel) {
  const MissionDef m;
  EXPECT_TRUE(m.rendezvous.empty());
  EXPECT_TRUE(m.arrivals.empty());
  EXPECT_DOUBLE_EQ(m.engagement.ugv_kill[2][2], 0.8);  // U3 deals with all threats (docs/decisions.md)
}

}  // namespace
}  // namespace mrsim::sim
