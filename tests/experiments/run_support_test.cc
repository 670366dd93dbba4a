#include "experiments/run_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "experiments/plan_problem.h"

namespace mrsim::experiments {
namespace {

TEST(ArrivalDetector, InterpolatesTheCrossingBetweenSamples) {
  // Distance falls 1 m per sample from 0.9 at t=0 (0.3 at t=0.6, 0.2 at t=0.7):
  // radius 0.25 is crossed half-way between t = 0.6 and 0.7.
  ArrivalDetector a(0.25);
  for (int k = 0; k <= 6; ++k) EXPECT_FALSE(a.Update(0.1 * k, 0.9 - 0.1 * k, 0.0));
  EXPECT_FALSE(a.arrived());
  EXPECT_TRUE(a.Update(0.7, 0.2, 0.2));
  EXPECT_TRUE(a.arrived());
  EXPECT_NEAR(a.time_s(), 0.65, 1e-12);
  EXPECT_NEAR(a.heading_rad(), 0.1, 1e-12);
  EXPECT_FALSE(a.Update(0.8, 0.1, 0.0));  // arrival is the first crossing only
  EXPECT_NEAR(a.time_s(), 0.65, 1e-12);
}

TEST(ArrivalDetector, HeadingInterpolatesAcrossPi) {
  ArrivalDetector a(1.0);
  a.Update(0.0, 2.0, std::numbers::pi - 0.1);
  a.Update(1.0, 0.0, -std::numbers::pi + 0.1);  // crossing at t = 0.5, heading at pi
  EXPECT_NEAR(a.time_s(), 0.5, 1e-12);
  EXPECT_NEAR(std::abs(a.heading_rad()), std::numbers::pi, 1e-9);
}

TEST(ArrivalDetector, InsideAtTheFirstSampleArrivesThen) {
  ArrivalDetector a(0.5);
  EXPECT_TRUE(a.Update(2.0, 0.1, 1.0));
  EXPECT_DOUBLE_EQ(a.time_s(), 2.0);
}

TEST(ParsePhysicsFlag, AcceptsTheTwoBackendsOnly) {
  EXPECT_EQ(ParsePhysicsFlag("--physics", "bullet"), sim::PhysicsBackend::kBullet);
  EXPECT_EQ(ParsePhysicsFlag("--physics", "kinematic"), sim::PhysicsBackend::kKinematic);
  EXPECT_THROW(ParsePhysicsFlag("--physics", "ode"), InputError);
}

}  // namespace
}  // namespace mrsim::experiments
