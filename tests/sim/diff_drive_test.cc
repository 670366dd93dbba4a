#include "sim/diff_drive.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "sim/error.h"

namespace mrsim::sim {
namespace {

constexpr double kR = 0.0205;  // e-puck wheel radius [m]
constexpr double kL = 0.053;   // e-puck axle length [m]
constexpr double kMax = 6.5;   // wheel speed limit [rad/s]
constexpr double kPi = std::numbers::pi;

TEST(DiffDrive, InverseMatchesTheTextbookFormula) {
  const DiffDrive d(kR, kL, 1e6);  // limit out of the way
  const double cmds[][2] = {{0.1, 0.0}, {0.0, 1.0}, {0.08, 0.7}, {-0.05, 0.3}, {0.12, -2.0}, {0.0, 0.0}};
  for (const auto& c : cmds) {
    const double v = c[0], w = c[1];
    const WheelSpeeds s = d.Inverse(v, w);
    EXPECT_NEAR(s.left_radps, (v - w * kL / 2) / kR, 1e-12) << v << " " << w;
    EXPECT_NEAR(s.right_radps, (v + w * kL / 2) / kR, 1e-12) << v << " " << w;
  }
}

TEST(DiffDrive, StraightDriveTurnsBothWheelsEquallyForward) {
  const DiffDrive d(kR, kL, kMax);
  const WheelSpeeds s = d.Inverse(0.1, 0.0);
  EXPECT_DOUBLE_EQ(s.left_radps, 0.1 / kR);
  EXPECT_DOUBLE_EQ(s.right_radps, 0.1 / kR);
  EXPECT_GT(s.left_radps, 0);
}

TEST(DiffDrive, TurningInPlaceCounterClockwiseSpinsTheWheelsOppositeRightForward) {
  const DiffDrive d(kR, kL, kMax);
  const WheelSpeeds s = d.Inverse(0.0, 1.0);
  EXPECT_NEAR(s.right_radps, 0.5 * kL / kR, 1e-12);
  EXPECT_NEAR(s.left_radps, -0.5 * kL / kR, 1e-12);
}

TEST(DiffDrive, SaturationScalesBothWheelsAndKeepsTheCurvature) {
  const DiffDrive d(kR, kL, kMax);
  const double v = 0.3, w = 2.0;  // 0.3 / 0.0205 = 14.6 rad/s > 6.5
  const double l = (v - w * kL / 2) / kR, r = (v + w * kL / 2) / kR;
  const double k = kMax / std::max(std::abs(l), std::abs(r));
  const WheelSpeeds s = d.Inverse(v, w);
  EXPECT_NEAR(s.left_radps, k * l, 1e-12);
  EXPECT_NEAR(s.right_radps, k * r, 1e-12);
  EXPECT_NEAR(std::max(std::abs(s.left_radps), std::abs(s.right_radps)), kMax, 1e-12);
  // Curvature w / v of the wheel speeds actually commanded equals the request.
  const double v_out = kR * (s.right_radps + s.left_radps) / 2;
  const double w_out = kR * (s.right_radps - s.left_radps) / kL;
  EXPECT_NEAR(w_out / v_out, w / v, 1e-9);
}

TEST(DiffDrive, CommandsWithinTheLimitAreNotScaled) {
  const DiffDrive d(kR, kL, kMax);
  const double v = 0.1, w = 0.5;  // wheels at 4.2 and 5.5 rad/s, below 6.5
  const WheelSpeeds s = d.Inverse(v, w);
  EXPECT_NEAR(s.left_radps, (v - w * kL / 2) / kR, 1e-12);
  EXPECT_NEAR(s.right_radps, (v + w * kL / 2) / kR, 1e-12);
  EXPECT_LT(s.right_radps, kMax);
}

TEST(DiffDrive, ForwardMatchesTheTextbookFormula) {
  const DiffDrive d(kR, kL, kMax);
  const WheelSpeeds s{2.0, 5.0};
  const Eigen::Vector2d vw = d.Forward(s);
  EXPECT_NEAR(vw.x(), kR * (5.0 + 2.0) / 2, 1e-15);
  EXPECT_NEAR(vw.y(), kR * (5.0 - 2.0) / kL, 1e-12);
}

TEST(DiffDrive, ForwardInvertsInverseBelowTheLimit) {
  const DiffDrive d(kR, kL, kMax);
  for (double v : {-0.08, 0.0, 0.05, 0.08})  // every wheel below 6.5 rad/s
    for (double w : {-1.5, 0.0, 0.4, 1.0}) {
      const Eigen::Vector2d vw = d.Forward(d.Inverse(v, w));
      EXPECT_NEAR(vw.x(), v, 1e-12);
      EXPECT_NEAR(vw.y(), w, 1e-12);
    }
}

TEST(DiffDrive, RejectsNonPositiveOrNonFiniteParameters) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_THROW(DiffDrive(0, kL, kMax), SimError);
  EXPECT_THROW(DiffDrive(-kR, kL, kMax), SimError);
  EXPECT_THROW(DiffDrive(kR, 0, kMax), SimError);
  EXPECT_THROW(DiffDrive(kR, kL, 0), SimError);
  EXPECT_THROW(DiffDrive(nan, kL, kMax), SimError);
  EXPECT_THROW(DiffDrive(kR, inf, kMax), SimError);
  EXPECT_THROW(DiffDrive(kR, kL, nan), SimError);
  const DiffDrive d(kR, kL, kMax);
  EXPECT_EQ(d.wheel_radius(), kR);
  EXPECT_EQ(d.axle_length(), kL);
  EXPECT_EQ(d.wheel_max(), kMax);
}

TEST(DiffDrive, InverseRejectsNonFiniteCommands) {
  const DiffDrive d(kR, kL, kMax);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_THROW(d.Inverse(nan, 0), SimError);
  EXPECT_THROW(d.Inverse(0, nan), SimError);
  EXPECT_THROW(d.Inverse(inf, 0), SimError);
  EXPECT_THROW(d.Inverse(0, -inf), SimError);
}

// Exact pose after the wheels turn by (dl, dr) [rad] at constant rates,
// from the instantaneous centre of rotation (independent of the library).
planners::Pose2 ExactArc(const planners::Pose2& p, double dl, double dr) {
  const double sl = kR * dl, sr = kR * dr;  // arc lengths of the wheels
  const double s = 0.5 * (sl + sr), dth = (sr - sl) / kL;
  planners::Pose2 q = p;
  if (dth == 0) {
    q.x += s * std::cos(p.theta);
    q.y += s * std::sin(p.theta);
    return q;
  }
  const double R = s / dth;  // signed radius of the centre's path
  const double cx = p.x - R * std::sin(p.theta), cy = p.y + R * std::cos(p.theta);
  q.theta = p.theta + dth;
  q.x = cx + R * std::sin(q.theta);
  q.y = cy - R * std::cos(q.theta);
  return q;
}

TEST(WheelOdometry, StraightRollMovesAlongTheHeadingByRadiusTimesAngle) {
  const DiffDrive d(kR, kL, kMax);
  WheelOdometry odo(d, {1.0, 2.0, kPi / 6});
  for (int i = 0; i < 100; ++i) odo.Update(0.05, 0.05);  // 5 rad per wheel
  const double s = kR * 5.0;
  EXPECT_NEAR(odo.pose().x, 1.0 + s * std::cos(kPi / 6), 1e-12);
  EXPECT_NEAR(odo.pose().y, 2.0 + s * std::sin(kPi / 6), 1e-12);
  EXPECT_NEAR(odo.pose().theta, kPi / 6, 1e-12);
}

TEST(WheelOdometry, OppositeWheelRotationTurnsOnTheSpot) {
  const DiffDrive d(kR, kL, kMax);
  WheelOdometry odo(d, {0.3, -0.2, 0.0});
  // A quarter turn: wheel arc kL/2 * pi/2 each way.
  const double phi = (kL / 2) * (kPi / 2) / kR;
  for (int i = 0; i < 50; ++i) odo.Update(-phi / 50, phi / 50);
  EXPECT_NEAR(odo.pose().x, 0.3, 1e-12);
  EXPECT_NEAR(odo.pose().y, -0.2, 1e-12);
  EXPECT_NEAR(std::remainder(odo.pose().theta - kPi / 2, 2 * kPi), 0.0, 1e-12);
}

TEST(WheelOdometry, ConstantWheelRatesTraceACircleOfTheExpectedRadius) {
  const DiffDrive d(kR, kL, kMax);
  // Right wheel 3x the left: centre-line radius R = L/2 (r+l)/(r-l) = L.
  const double R = kL;
  const double phi_total_l = (R - kL / 2) * 2 * kPi / kR;  // one full circle
  const double phi_total_r = (R + kL / 2) * 2 * kPi / kR;
  WheelOdometry odo(d, {0, 0, 0});
  const int n = 400;
  for (int i = 0; i < n; ++i) {
    odo.Update(phi_total_l / n, phi_total_r / n);
    if (i == n / 2 - 1) {  // half-way: opposite side of the circle centred at (0, R)
      EXPECT_NEAR(odo.pose().x, 0.0, 1e-12);
      EXPECT_NEAR(odo.pose().y, 2 * R, 1e-12);
      EXPECT_NEAR(odo.pose().theta, kPi, 1e-12);
    }
    if (i == n / 4 - 1) {  // quarter: (R, R) heading +y
      EXPECT_NEAR(odo.pose().x, R, 1e-12);
      EXPECT_NEAR(odo.pose().y, R, 1e-12);
    }
  }
  EXPECT_NEAR(odo.pose().x, 0.0, 1e-12);
  EXPECT_NEAR(odo.pose().y, 0.0, 1e-12);
  EXPECT_NEAR(std::remainder(odo.pose().theta, 2 * kPi), 0.0, 1e-12);
}

TEST(WheelOdometry, PiecewiseConstantHistoryEndsOnTheExactArcs) {
  const DiffDrive d(kR, kL, kMax);
  // (left, right) wheel rates [rad/s] held for `seconds`, sampled every dt.
  struct Segment {
    double left, right, seconds;
  };
  const std::vector<Segment> history = {
      {4.0, 4.0, 1.0}, {2.0, 5.0, 0.8}, {-3.0, 3.0, 0.25}, {6.0, 1.5, 1.2}, {-2.0, -2.0, 0.5}, {0.0, 4.0, 0.6}};
  const double dt = 0.01;
  WheelOdometry odo(d, {0.1, -0.4, 0.3});
  planners::Pose2 exact{0.1, -0.4, 0.3};
  for (const Segment& s : history) {
    const int steps = static_cast<int>(std::lround(s.seconds / dt));
    for (int i = 0; i < steps; ++i) odo.Update(s.left * dt, s.right * dt);
    exact = ExactArc(exact, s.left * steps * dt, s.right * steps * dt);
    EXPECT_NEAR(odo.pose().x, exact.x, 1e-10);
    EXPECT_NEAR(odo.pose().y, exact.y, 1e-10);
    EXPECT_NEAR(std::remainder(odo.pose().theta - exact.theta, 2 * kPi), 0.0, 1e-10);
  }
  // Not a trivially small motion: the robot travelled several centimetres.
  EXPECT_GT(std::hypot(exact.x - 0.1, exact.y + 0.4), 0.05);
}

TEST(WheelOdometry, StepSizeDoesNotChangeAConstantRateArc) {
  // Arc integration is exact: one big step equals many small ones.
  const DiffDrive d(kR, kL, kMax);
  WheelOdometry fine(d, {0, 0, 0}), coarse(d, {0, 0, 0});
  for (int i = 0; i < 1000; ++i) fine.Update(0.002, 0.007);
  coarse.Update(2.0, 7.0);
  EXPECT_NEAR(fine.pose().x, coarse.pose().x, 1e-12);
  EXPECT_NEAR(fine.pose().y, coarse.pose().y, 1e-12);
  EXPECT_NEAR(fine.pose().theta, coarse.pose().theta, 1e-12);
}

}  // namespace
}  // namespace mrsim::sim
