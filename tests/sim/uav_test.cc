#include "sim/uav.h"

#include "planners/team/policy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "planners/limit_cycle.h"
#include "sim/urdf_model.h"
#include "sim/world_file.h"

namespace mrsim::sim {
namespace {

const std::string kSrc = MRSIM_SOURCE_DIR;

std::string UavWorld(const std::string& extra_uav = "", const std::string& waypoints =
                                                            "<mrsim:waypoint>0.8 -0.8</mrsim:waypoint>"
                                                            "<mrsim:waypoint>0.8 0.8</mrsim:waypoint>"
                                                            "<mrsim:waypoint>-0.8 0.8</mrsim:waypoint>"
                                                            "<mrsim:waypoint>-0.8 -0.8</mrsim:waypoint>") {
  return "<?xml version=\"1.0\"?>\n<sdf version=\"1.9\" xmlns:mrsim=\"https://mrsim.dev/sdf/1\">\n<world name=\"w\">\n"
         "<mrsim:arena><mrsim:min>-1.5 -1.5</mrsim:min><mrsim:max>1.5 1.5</mrsim:max></mrsim:arena>\n"
         "<include><uri>../models/quadrotor.urdf</uri><name>uav1</name><pose>-0.8 -0.8 1.0 0 0 0</pose>\n"
         "<mrsim:uav><mrsim:altitude>1.0</mrsim:altitude><mrsim:speed>0.3</mrsim:speed><mrsim:loop>false</mrsim:loop>" +
         waypoints + extra_uav + "</mrsim:uav></include>\n</world>\n</sdf>\n";
}

TEST(QuadrotorModel, UrdfLoadsWithGimbalCameraAndFourRotors) {
  const UrdfModel urdf = LoadUrdf(kSrc + "/models/quadrotor.urdf");
  EXPECT_GE(urdf.FindLink("camera_link"), 0);
  const QuadrotorModel q = LoadQuadrotorModel(kSrc + "/models/quadrotor.urdf");
  // Masses written in the URDF: hub 0.44, rotors 4 x 0.01, gimbal 2 x 0.01, camera 0.02.
  EXPECT_NEAR(q.mass_kg, 0.52, 1e-12);
  // 0.30 m motor-to-motor span: rotors 0.15 m from the centre, one per quadrant.
  double spin_sum = 0;
  for (const auto& r : q.rotor_B) {
    EXPECT_NEAR(r.head<2>().norm(), 0.15, 1e-9);
  }
  for (double s : q.spin) spin_sum += s;
  EXPECT_EQ(spin_sum, 0.0);  // two rotors each way: no net reaction torque in hover
  // At zero gimbal angles the optical axis (+x of camera_link) points down.
  const Eigen::Isometry3d X_BC = q.X_BR * q.X_RT * q.X_TC;
  EXPECT_NEAR((X_BC.linear().col(0) - Eigen::Vector3d(0, 0, -1)).norm(), 0, 1e-12);
  EXPECT_NEAR(X_BC.translation().z(), -0.075, 1e-12);
  // Gimbal range from the URDF's <limit lower="-0.8" upper="0.8">.
  EXPECT_EQ(q.roll_limit_rad[0], -0.8);
  EXPECT_EQ(q.tilt_limit_rad[1], 0.8);
}

TEST(LimitCycle, FieldConvergesToTheCircleOfRadiusR) {
  planners::LimitCycleOptions o;
  o.radius_m = 0.2;
  planners::LimitCycleNavigator nav({Eigen::Vector2d(1, 2)}, false, o);
  // Follow the field from a far point: the distance to the centre tends to r.
  for (const Eigen::Vector2d& start : {Eigen::Vector2d(2.5, 2), Eigen::Vector2d(1.05, 2.02)}) {
    Eigen::Vector2d p = start;
    for (int k = 0; k < 40000; ++k) p += 1e-4 * nav.FieldDirection(p);
    EXPECT_NEAR((p - Eigen::Vector2d(1, 2)).norm(), 0.2, 2e-3);
  }
  // s = -1 (single waypoint): counter-clockwise on the cycle.
  const Eigen::Vector2d d = nav.FieldDirection(Eigen::Vector2d(1.2, 2));
  EXPECT_NEAR(d.x(), 0, 1e-12);
  EXPECT_NEAR(d.y(), 1, 1e-12);
}

TEST(LimitCycle, TurnDirectionFollowsThePath) {
  // Square visited counter-clockwise: every turn is a left turn, s = -1.
  planners::LimitCycleNavigator ccw({{1, -1}, {1, 1}, {-1, 1}, {-1, -1}}, true);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(ccw.direction(i), -1.0);
  planners::LimitCycleNavigator cw({{-1, -1}, {-1, 1}, {1, 1}, {1, -1}}, true);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(cw.direction(i), 1.0);
}

struct FlightStats {
  std::vector<double> closest_m;  // per waypoint
  double max_tilt_rad = 0, max_alt_err_m = 0, rms_alt_err_m = 0, max_cross_m = 0, rms_cross_m = 0;
  int reached = 0;
  double time_s = 0;
};

// The UAVs of `def` flown by the patrol of planners/team (reference (2.1)
// advanced every physics step, as sim::World and RunEpisode do it).
struct Patrolled {
  explicit Patrolled(const WorldDef& def) : sim(def), patrol(Routes(def), sim.dt_s()) {}
  static std::vector<planners::team::UavPatrol::Route> Routes(const WorldDef& def) {
    std::vector<planners::team::UavPatrol::Route> r;
    for (const UavDef& u : def.uavs) r.push_back({u.waypoints_m, u.loop, InitialReference(u)});
    return r;
  }
  void Step() {
    planners::team::Observation obs;
    obs.t_s = sim.time_s();
    const planners::team::Commands c = patrol.Act(obs);
    for (size_t i = 0; i < c.uavs.size(); ++i) sim.SetReference(static_cast<int>(i), c.uavs[i].s, c.uavs[i].u_radps);
    sim.Step();
  }
  UavSim sim;
  planners::team::UavPatrol patrol;
};

FlightStats Fly(const WorldDef& def, double max_time_s) {
  Patrolled flight(def);
  UavSim& sim = flight.sim;
  const planners::LimitCycleNavigator& nav = flight.patrol.navigator(0);
  const auto& wps = def.uavs[0].waypoints_m;
  FlightStats st;
  st.closest_m.assign(wps.size(), 1e9);
  double sum_alt2 = 0, sum_ct2 = 0;
  int n = 0;
  int seg = 0;  // waypoint being approached by the reference
  while (sim.time_s() < max_time_s && nav.reached_count() < static_cast<int>(wps.size())) {
    flight.Step();
    const UavState s = sim.state(0);
    const UavReference& r = sim.reference(0);
    const Eigen::Vector3d p = s.X_WB.translation();
    seg = std::min<int>(nav.reached_count(), static_cast<int>(wps.size()) - 1);
    for (int k = std::max(0, seg - 1); k <= seg; ++k)
      st.closest_m[k] = std::min(st.closest_m[k], (p.head<2>() - wps[k]).norm());
    if (sim.time_s() > 3.0) {  // after the start transient
      const double alt = p.z() - def.uavs[0].altitude_m;
      const double ct = -std::sin(r.s.psi_rad) * (p.x() - r.s.x_m) + std::cos(r.s.psi_rad) * (p.y() - r.s.y_m);
      st.max_alt_err_m = std::max(st.max_alt_err_m, std::abs(alt));
      st.max_cross_m = std::max(st.max_cross_m, std::abs(ct));
      sum_alt2 += alt * alt;
      sum_ct2 += ct * ct;
      ++n;
    }
    st.max_tilt_rad = std::max(st.max_tilt_rad, s.tilt_rad);
  }
  st.reached = nav.reached_count();
  st.time_s = sim.time_s();
  st.rms_alt_err_m = std::sqrt(sum_alt2 / std::max(n, 1));
  st.rms_cross_m = std::sqrt(sum_ct2 / std::max(n, 1));
  return st;
}

TEST(UavSim, FollowsItsWaypointsInBulletUprightAtAltitude) {
  const WorldDef def = ParseWorld(UavWorld(), kSrc + "/worlds/inline.world");
  const FlightStats st = Fly(def, 60.0);
  std::printf("[uav] reached %d/4 waypoints in %.2f s; closest approach [m]: %.3f %.3f %.3f %.3f\n", st.reached,
              st.time_s, st.closest_m[0], st.closest_m[1], st.closest_m[2], st.closest_m[3]);
  std::printf("[uav] cross-track error vs (2.1): max %.4f m rms %.4f m; altitude error: max %.4f m rms %.4f m; max tilt %.3f rad\n",
              st.max_cross_m, st.rms_cross_m, st.max_alt_err_m, st.rms_alt_err_m, st.max_tilt_rad);
  ASSERT_EQ(st.reached, 4);
  // The reference passes within switch_factor * r = 0.18 m of each waypoint; the
  // body must follow within a few centimetres of it.
  for (double d : st.closest_m) EXPECT_LT(d, 0.25);
  EXPECT_LT(st.max_tilt_rad, 0.5);  // upright: never beyond the commanded tilt bound
  EXPECT_LT(st.max_alt_err_m, 0.05);
  EXPECT_LT(st.max_cross_m, 0.10);
  // 4 legs of 1.6 m at 0.3 m/s take at least 6.4 / 0.3 = 21 s (less the cut corners).
  EXPECT_GT(st.time_s, 0.8 * (3 * 1.6) / 0.3);
}

TEST(UavSim, HoversUnderGravityWithRotorsCarryingTheWeight) {
  // One waypoint right below the start: the UAV circles it on its limit cycle;
  // in steady state the four thrusts sum to m g (vertical balance).
  const WorldDef def = ParseWorld(UavWorld("", "<mrsim:waypoint>-0.8 -0.8</mrsim:waypoint>"), kSrc + "/worlds/inline.world");
  Patrolled flight(def);
  UavSim& sim = flight.sim;
  const double m = LoadQuadrotorModel(kSrc + "/models/quadrotor.urdf").mass_kg;
  for (int k = 0; k < 2000; ++k) flight.Step();
  const UavState s = sim.state(0);
  double total = 0;
  for (double f : s.thrust_n) total += f;
  // Circling at v = 0.3 m/s on r = 0.12 m needs a centripetal a = v^2 / r = 0.75 m/s^2:
  // thrust = m sqrt(g^2 + a^2).
  const double a = 0.3 * 0.3 / 0.12;
  EXPECT_NEAR(total, m * std::hypot(9.81, a), 0.05 * m * 9.81);
  EXPECT_NEAR(s.X_WB.translation().z(), 1.0, 0.02);
  // The gimbal cancels the bank: the camera looks straight down.
  const Eigen::Vector3d axis = sim.camera_pose(0).linear().col(0);
  EXPECT_GT(s.tilt_rad, 0.03);
  EXPECT_NEAR((axis - Eigen::Vector3d(0, 0, -1)).norm(), 0, 1e-9);
}

TEST(UavSim, ReplaysBitForBit) {
  const WorldDef def = ParseWorld(UavWorld(), kSrc + "/worlds/inline.world");
  Patrolled a(def), b(def);
  for (int k = 0; k < 1000; ++k) {
    a.Step();
    b.Step();
  }
  EXPECT_EQ(a.sim.state_hash(), b.sim.state_hash());
}

TEST(UavSim, GimbalPointsAtTheLookAtPoint) {
  const WorldDef def =
      ParseWorld(UavWorld("<mrsim:camera><mrsim:look_at>-0.5 -0.6 0</mrsim:look_at></mrsim:camera>"), kSrc + "/worlds/inline.world");
  UavSim sim(def);
  for (int k = 0; k < 200; ++k) sim.Step();
  const Eigen::Isometry3d X_WC = sim.camera_pose(0);
  const Eigen::Vector3d to = (Eigen::Vector3d(-0.5, -0.6, 0) - X_WC.translation()).normalized();
  // Aimed from the gimbal centre; the camera sits a few cm below it.
  EXPECT_GT(X_WC.linear().col(0).dot(to), std::cos(0.05));
}

}  // namespace
}  // namespace mrsim::sim
