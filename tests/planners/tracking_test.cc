#include "planners/tracking.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "planners/error.h"

namespace mrsim::planners {
namespace {

// A hand-made node sequence: segment 0 lasts 3.5 steps, segment 1 6.5 steps,
// segment 2 half a step (skipped by lines 24-30), segment 3 9.5 steps.
VmcPath HandPath() {
  VmcPath p;
  p.Resize(5);
  p.t << 0.0, 0.35, 1.0, 1.05, 2.0;
  p.x << 0.0, 0.3, 0.3, 0.31, 1.0;
  p.y << 0.0, 0.0, 0.6, 0.6, 0.6;
  p.v << 0.1, 0.2, 0.3, 0.4, 0.5;
  p.w << 0.01, 0.02, 0.03, 0.04, 0.05;
  p.theta << 0, 0, 0, 0, 0;
  return p;
}

TEST(Algorithm6, DesiredConditionsFollowTheThesisSteps) {
  Algorithm6Reference ref(HandPath(), 0.1);
  // Segment 0: n = floor(3.5) = 3; p = 1, 2, 3, 4 (the thesis's p > n test
  // lets p reach n + 1 before moving on).
  for (int p = 1; p <= 4; ++p) {
    const DesiredState d = ref.Next();
    EXPECT_NEAR(d.x, 0.3 * p / 3, 1e-12) << p;
    EXPECT_NEAR(d.y, 0.0, 1e-12);
    EXPECT_NEAR(d.v, 0.1, 1e-12);
    EXPECT_EQ(d.w, 0.0);
    EXPECT_NEAR(d.theta, 0.0, 1e-12);
  }
  // Entering segment 1 (n = floor(6.5) = 6): node 1 with (v*(1), w*(1)).
  DesiredState d = ref.Next();
  EXPECT_EQ(ref.node(), 1);
  EXPECT_NEAR(d.x, 0.3, 1e-12);
  EXPECT_NEAR(d.y, 0.0, 1e-12);
  EXPECT_NEAR(d.v, 0.2, 1e-12);
  EXPECT_NEAR(d.w, 0.02, 1e-12);
  EXPECT_NEAR(d.theta, std::numbers::pi / 2, 1e-12);
  for (int p = 1; p <= 7; ++p) {
    d = ref.Next();
    EXPECT_NEAR(d.y, 0.6 * p / 6, 1e-12) << p;
    EXPECT_EQ(d.w, 0.0);
  }
  // Entering segment 2 (p > n again): node 2 with its speeds.
  d = ref.Next();
  EXPECT_EQ(ref.node(), 2);
  EXPECT_NEAR(d.x, 0.3, 1e-12);
  EXPECT_NEAR(d.y, 0.6, 1e-12);
  EXPECT_NEAR(d.v, 0.3, 1e-12);
  EXPECT_NEAR(d.w, 0.03, 1e-12);
  // Segment 2 is shorter than a step: lines 24-30 jump to node 3 and keep
  // node 2's speeds, heading from node 2 to node 3.
  d = ref.Next();
  EXPECT_EQ(ref.node(), 3);
  EXPECT_NEAR(d.x, 0.31, 1e-12);
  EXPECT_NEAR(d.y, 0.6, 1e-12);
  EXPECT_NEAR(d.v, 0.3, 1e-12);
  EXPECT_NEAR(d.w, 0.03, 1e-12);
  EXPECT_NEAR(d.theta, 0.0, 1e-12);
  // Segment 3: n = floor(9.4999...) = 9.
  d = ref.Next();
  EXPECT_NEAR(d.x, 0.31 + 0.69 / 9, 1e-12);
  for (int i = 0; i < 30; ++i) d = ref.Next();
  // Past the last node: the goal at rest.
  EXPECT_NEAR(d.x, 1.0, 1e-12);
  EXPECT_NEAR(d.y, 0.6, 1e-12);
  EXPECT_EQ(d.v, 0.0);
}

TEST(PathReference, ReproducesTheNodesAndRestsAfterArrival) {
  PathInfo info;
  const int N = 10;
  info.lambda = Eigen::VectorXd::Ones(N + 1);
  const Lgl lgl = MakeLgl(N);
  for (int k = 1; k < N; ++k) info.lambda(k) = 1 + 0.01 * std::sin(std::numbers::pi * (lgl.tau(k) + 1) / 2);
  info.geometry.start = {0, 0};
  info.geometry.goal = {1, 0.5};
  info.geometry.reference = {2, -3};
  info.geometry.t0_s = 1.0;
  info.tf_s = 13.0;
  const VmcPath nodes = ReconstructVmcPath(info);
  const PathReference ref(info);
  for (int k = 0; k <= N; ++k) {
    const DesiredState d = ref.At(nodes.t(k));
    EXPECT_NEAR(d.x, nodes.x(k), 1e-12);
    EXPECT_NEAR(d.y, nodes.y(k), 1e-12);
    EXPECT_NEAR(d.v, nodes.v(k), 1e-9);
    EXPECT_NEAR(d.w, nodes.w(k), 1e-8);
    EXPECT_NEAR(WrapAngle(d.theta - nodes.theta(k)), 0.0, 1e-9);
  }
  // Between nodes the interpolant follows a smooth path: midpoints close to
  // the chord of neighbouring nodes.
  const DesiredState mid = ref.At(0.5 * (nodes.t(4) + nodes.t(5)));
  EXPECT_NEAR(mid.x, 0.5 * (nodes.x(4) + nodes.x(5)), 0.01);
  const DesiredState after = ref.At(20.0);
  EXPECT_NEAR(after.x, 1.0, 1e-12);
  EXPECT_NEAR(after.y, 0.5, 1e-12);
  EXPECT_EQ(after.v, 0.0);
  EXPECT_EQ(after.w, 0.0);
  const DesiredState before = ref.At(0.0);
  EXPECT_NEAR(before.x, 0.0, 1e-12);
}

// Kanayama et al. (1990), as the thesis uses it:
//   v = v_r cos e_theta + K_x e_x,  w = w_r + v_r (K_y e_y + K_theta sin e_theta),
// errors in the robot frame. Gains and limits chosen so nothing saturates.
KanayamaGains Unsaturated() {
  KanayamaGains k;
  k.kx = 2.0;
  k.ky = 400.0;
  k.ktheta = 40.0;
  k.v_max_mps = 10.0;
  k.w_max_radps = 100.0;
  return k;
}

TEST(Kanayama, ControlOutputForGivenErrors) {
  // Robot at the origin facing +y (theta = pi/2): the robot frame's x axis
  // is world +y and its y axis world -x, so a reference 0.05 m ahead (world
  // +y) and 0.02 m to the left (world -x) gives e_x = 0.05, e_y = 0.02.
  const double pi = std::numbers::pi;
  const Pose2 pose{0.0, 0.0, pi / 2};
  const DesiredState ref{-0.02, 0.05, pi / 2 + 0.3, 0.08, 0.4};  // e_theta = 0.3
  const Eigen::Vector2d u = KanayamaControl(pose, ref, Unsaturated());
  // v = 0.08 cos(0.3) + 2 (0.05) = 0.0764269 + 0.1
  EXPECT_NEAR(u(0), 0.08 * 0.955336489125606 + 0.1, 1e-12);
  // w = 0.4 + 0.08 (400 (0.02) + 40 sin(0.3)) = 0.4 + 0.08 (8 + 11.8208083)
  EXPECT_NEAR(u(1), 0.4 + 0.08 * (8.0 + 40 * 0.29552020666133955), 1e-12);
}

TEST(Kanayama, ErrorsAreInTheRobotFrameAndTheHeadingErrorIsWrapped) {
  // theta = pi - 0.1, reference heading -pi + 0.2: e_theta = wrap(-2 pi + 0.3) = 0.3.
  // World offset (dx, dy) = (-0.03, 0.04) in the robot frame:
  // e_x = cos(th) dx + sin(th) dy, e_y = -sin(th) dx + cos(th) dy.
  const double pi = std::numbers::pi, th = pi - 0.1;
  const Pose2 pose{1.0, 2.0, th};
  const DesiredState ref{0.97, 2.04, -pi + 0.2, 0.1, -0.2};
  const double c = -0.9950041652780257, s = 0.09983341664682836;  // cos(pi - 0.1), sin(pi - 0.1)
  const double ex = c * -0.03 + s * 0.04, ey = -s * -0.03 + c * 0.04;
  const Eigen::Vector2d u = KanayamaControl(pose, ref, Unsaturated());
  EXPECT_NEAR(u(0), 0.1 * 0.955336489125606 + 2.0 * ex, 1e-12);
  EXPECT_NEAR(u(1), -0.2 + 0.1 * (400.0 * ey + 40.0 * 0.29552020666133955), 1e-12);
  // At rest on the reference: (v, w) = (v_r, w_r).
  const Eigen::Vector2d on = KanayamaControl({0.3, -0.2, 0.7}, {0.3, -0.2, 0.7, 0.05, 0.3}, Unsaturated());
  EXPECT_NEAR(on(0), 0.05, 1e-15);
  EXPECT_NEAR(on(1), 0.3, 1e-15);
}

TEST(Kanayama, OutputSaturatesAtTheLimits) {
  KanayamaGains k = Unsaturated();
  k.v_max_mps = 0.13;
  k.w_max_radps = 2.0;
  // e_x = 1 m ahead: v = 0.1 + 2 > 0.13; e_y = -1 m: w = 0.1 (400 (-1)) < -2.
  const Eigen::Vector2d u = KanayamaControl({0, 0, 0}, {1.0, -1.0, 0.0, 0.1, 0.0}, k);
  EXPECT_EQ(u(0), 0.13);
  EXPECT_EQ(u(1), -2.0);
  const Eigen::Vector2d back = KanayamaControl({0, 0, 0}, {-1.0, 1.0, 0.0, 0.1, 0.0}, k);
  EXPECT_EQ(back(0), -0.13);
  EXPECT_EQ(back(1), 2.0);
}

TEST(Kanayama, ConvergesFromAnOffsetStart) {
  // Reference: straight line along +x at 0.1 m/s; robot 5 cm to the side,
  // 3 cm behind, heading 30 deg off.
  KanayamaGains k;
  Pose2 pose{-0.03, 0.05, 30 * std::numbers::pi / 180};
  const double dt = 0.01;
  double max_lateral_late = 0;
  for (int i = 0; i < 3000; ++i) {
    const double t = i * dt;
    DesiredState r;
    r.x = 0.1 * t;
    r.v = 0.1;
    const Eigen::Vector2d u = KanayamaControl(pose, r, k);
    EXPECT_LE(std::abs(u(0)), k.v_max_mps + 1e-12);
    EXPECT_LE(std::abs(u(1)), k.w_max_radps + 1e-12);
    pose = IntegrateUnicycle(pose, u(0), u(1), dt);
    if (t > 20) max_lateral_late = std::max(max_lateral_late, std::abs(pose.y));
  }
  EXPECT_LT(max_lateral_late, 1e-3);
  EXPECT_NEAR(pose.x, 0.1 * 30, 1e-3);
  EXPECT_NEAR(pose.theta, 0.0, 1e-3);
}

TEST(Kanayama, TracksACircle) {
  // Reference circle of radius 0.2 m at 0.08 m/s (w = 0.4 rad/s).
  KanayamaGains k;
  const double R = 0.2, v = 0.08, w = v / R, dt = 0.01;
  Pose2 pose{R + 0.04, 0.0, std::numbers::pi / 2 - 0.3};
  double err = 0;
  for (int i = 0; i < 4000; ++i) {
    const double t = i * dt, a = w * t;
    DesiredState r{R * std::cos(a), R * std::sin(a), a + std::numbers::pi / 2, v, w};
    const Eigen::Vector2d u = KanayamaControl(pose, r, k);
    pose = IntegrateUnicycle(pose, u(0), u(1), dt);
    if (t > 30) err = std::max(err, std::hypot(pose.x - R * std::cos(w * (t + dt)), pose.y - R * std::sin(w * (t + dt))));
  }
  EXPECT_LT(err, 2e-3);
}

TEST(Unicycle, ArcIntegrationIsExact) {
  // Quarter circle of radius 1: v = 1, w = 1 for pi/2 s from (0, 0, 0) ends at (1, 1, pi/2).
  const Pose2 p = IntegrateUnicycle({0, 0, 0}, 1.0, 1.0, std::numbers::pi / 2);
  EXPECT_NEAR(p.x, 1.0, 1e-12);
  EXPECT_NEAR(p.y, 1.0, 1e-12);
  EXPECT_NEAR(p.theta, std::numbers::pi / 2, 1e-12);
  const Pose2 q = IntegrateUnicycle({1, 2, std::numbers::pi}, 0.5, 0.0, 2.0);
  EXPECT_NEAR(q.x, 0.0, 1e-12);
  EXPECT_NEAR(q.y, 2.0, 1e-12);
}

TEST(Algorithm6, RejectsBadInput) {
  EXPECT_THROW(Algorithm6Reference(HandPath(), 0.0), PlannerError);
  PathInfo bad;
  bad.lambda = Eigen::VectorXd::Ones(2);
  bad.tf_s = 1;
  EXPECT_THROW(PathReference{bad}, PlannerError);
}

}  // namespace
}  // namespace mrsim::planners
