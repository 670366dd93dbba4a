#include "sim/uav.h"

#include "sim/model.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "sim/camera.h"
#include "sim/error.h"
#include "sim/internal/bullet_world.h"
#include "sim/mesh.h"
#include "sim/physics.h"
#include "sim/urdf_model.h"

namespace mrsim::sim {

using internal::FromBt;
using internal::ToBt;

namespace {

FileError UrdfProblem(const std::string& file, const std::string& message) {
  return FileError({Diagnostic{file, 0, "", "not a quadrotor (models/quadrotor.urdf): " + message}});
}


Eigen::Vector3d Vee(const Eigen::Matrix3d& S) { return Eigen::Vector3d(S(2, 1), S(0, 2), S(1, 0)); }

constexpr int kGroupStatic = 1, kGroupUav = 2;

}  // namespace

QuadrotorModel LoadQuadrotorModel(const std::string& path) { return ExtractQuadrotor(LoadUrdf(path)); }

QuadrotorModel ExtractQuadrotor(const UrdfModel& urdf) {
  const std::string& path = urdf.file;
  QuadrotorModel q;
  // Pose of every link in the base frame at zero joint angles.
  std::map<std::string, Eigen::Isometry3d> X_BL{{urdf.root_link, Eigen::Isometry3d::Identity()}};
  for (bool grew = true; grew;) {
    grew = false;
    for (const auto& j : urdf.joints)
      if (X_BL.count(j.parent) && !X_BL.count(j.child)) {
        X_BL[j.child] = X_BL[j.parent] * j.X_PJ;
        grew = true;
      }
  }
  // Merged mass properties (the gimbal moves little mass; taken at zero angles).
  for (const auto& l : urdf.links)
    if (l.inertial) {
      q.mass_kg += l.inertial->mass_kg;
      q.com_B += l.inertial->mass_kg * (X_BL.at(l.name) * l.inertial->X_LI.translation());
    }
  q.com_B /= q.mass_kg;
  for (const auto& l : urdf.links)
    if (l.inertial) {
      const Eigen::Isometry3d X = X_BL.at(l.name) * l.inertial->X_LI;
      const Eigen::Vector3d r = X.translation() - q.com_B;
      q.inertia_kgm2 += X.linear() * l.inertial->inertia_kgm2 * X.linear().transpose() +
                        l.inertial->mass_kg * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
    }
  const Eigen::Matrix3d& I = q.inertia_kgm2;
  if (std::abs(I(0, 1)) + std::abs(I(0, 2)) + std::abs(I(1, 2)) > 1e-6 * I.trace())
    throw UrdfProblem(path, "the merged inertia must be diagonal in the base axes (a symmetric vehicle)");
  int n = 0;
  for (const auto& j : urdf.joints) {
    if (j.parent != urdf.root_link || j.child.rfind("rotor", 0) != 0) continue;
    if (j.kind != UrdfJointKind::kFixed) throw UrdfProblem(path, "rotor link \"" + j.child + "\" must be on a fixed joint");
    if (n == 4) throw UrdfProblem(path, "more than four rotor_* links on the base");
    q.rotor_B[n] = j.X_PJ.translation();
    const double xy = q.rotor_B[n].x() * q.rotor_B[n].y();
    if (std::abs(xy) < 1e-9) throw UrdfProblem(path, "rotor \"" + j.child + "\" must lie off the base x and y axes (X layout)");
    q.spin[n] = xy > 0 ? 1.0 : -1.0;
    ++n;
  }
  if (n != 4) throw UrdfProblem(path, "expected four rotor_* links fixed to the base, found " + std::to_string(n));
  auto joint = [&](const std::string& name, UrdfJointKind kind, const Eigen::Vector3d& axis) -> const UrdfJoint& {
    for (const auto& j : urdf.joints)
      if (j.name == name) {
        if (j.kind != kind) throw UrdfProblem(path, "joint \"" + name + "\" has the wrong type");
        if (!j.X_PJ.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-9) && kind != UrdfJointKind::kFixed)
          throw UrdfProblem(path, "joint \"" + name + "\" frame must not be rotated");
        if (kind != UrdfJointKind::kFixed && !j.axis.isApprox(axis, 1e-9))
          throw UrdfProblem(path, "joint \"" + name + "\" must turn about " + (axis.x() > 0 ? "x" : "y"));
        return j;
      }
    throw UrdfProblem(path, "missing joint \"" + name + "\"");
  };
  const UrdfJoint& roll = joint("gimbal_roll", UrdfJointKind::kRevolute, Eigen::Vector3d::UnitX());
  const UrdfJoint& tilt = joint("gimbal_tilt", UrdfJointKind::kRevolute, Eigen::Vector3d::UnitY());
  const UrdfJoint& cam = joint("camera_joint", UrdfJointKind::kFixed, Eigen::Vector3d::UnitX());
  if (roll.parent != urdf.root_link || tilt.parent != roll.child || cam.parent != tilt.child)
    throw UrdfProblem(path, "expected base_link -> gimbal_roll -> gimbal_tilt -> camera_joint");
  q.X_BR = roll.X_PJ;
  q.X_RT = tilt.X_PJ;
  q.X_TC = cam.X_PJ;
  q.roll_limit_rad[0] = roll.lower_limit;
  q.roll_limit_rad[1] = roll.upper_limit;
  q.tilt_limit_rad[0] = tilt.lower_limit;
  q.tilt_limit_rad[1] = tilt.upper_limit;
  if (!(q.roll_limit_rad[0] < 0 && q.roll_limit_rad[1] > 0 && q.tilt_limit_rad[0] < 0 && q.tilt_limit_rad[1] > 0))
    throw UrdfProblem(path, "the gimbal joints' <limit lower upper> must contain 0");

  return q;
}

namespace {

struct Uav {
  UavDef def;
  QuadrotorModel model;
  btRigidBody* body = nullptr;
  Eigen::Matrix4d mixer_inv = Eigen::Matrix4d::Identity();  // f = mixer_inv * [T, tau]
  std::array<double, 4> thrust{};  // rotor states [N]
  double f_max = 0;
  double z_integral = 0;
  double roll = 0, tilt = 0;
  UavReference ref;
};

}  // namespace

struct UavSim::Impl : internal::BulletWorld {
  std::vector<Uav> uavs;
  UavControlOptions opt;
  Eigen::Vector3d gravity = Eigen::Vector3d(0, 0, -9.81);
  double dt = 0, t = 0;

  const Uav& at(int i) const {
    if (i < 0 || i >= static_cast<int>(uavs.size())) throw SimError("uav sim: UAV index " + std::to_string(i) + " out of range");
    return uavs[i];
  }
  static void UpdateReference(Uav& u, const planners::UavTrajectoryState& desired, double u_radps) {
    UavReference& r = u.ref;
    r.s = desired;
    const planners::UavTrajectoryState& s = r.s;
    r.u_radps = u_radps;
    const double c = std::cos(s.psi_rad), sn = std::sin(s.psi_rad);
    r.p_m = Eigen::Vector3d(s.x_m, s.y_m, s.h_m);
    r.v_mps = Eigen::Vector3d(s.v_mps * c, s.v_mps * sn, 0);                     // (2.1)
    r.a_mps2 = Eigen::Vector3d(-s.v_mps * r.u_radps * sn, s.v_mps * r.u_radps * c, 0);  // d/dt of (2.1)
  }
  void Control(Uav& u);
};

UavSim::UavSim(const WorldDef& def, double dt_s, const UavControlOptions& options)
    : UavSim(*Model::Compile(def), dt_s, options) {}

UavSim::UavSim(const Model& model, double dt_s, const UavControlOptions& options) : impl_(std::make_unique<Impl>()) {
  const WorldDef& def = model.def();
  Impl& m = *impl_;
  m.opt = options;
  m.dt = dt_s > 0 ? dt_s : def.dt_s;
  if (!(std::isfinite(m.dt) && m.dt > 0 && m.dt <= 0.1)) throw SimError("uav sim: dt_s must be in (0, 0.1]");
  if (!def.gravity_mps2.allFinite() || !(def.gravity_mps2.z() < 0)) throw SimError("uav sim: gravity must be finite and point down");
  if (!(options.thrust_to_weight > 1 && std::isfinite(options.thrust_to_weight)))
    throw SimError("uav sim: thrust_to_weight must be > 1");
  m.gravity = def.gravity_mps2;
  // Everything that can fail on input is read before the world exists.
  std::vector<UavDef> defs = def.uavs;
  std::sort(defs.begin(), defs.end(), [](const UavDef& a, const UavDef& b) { return a.name < b.name; });
  std::map<std::string, QuadrotorModel> models;
  for (size_t i = 0; i < defs.size(); ++i) {
    const UavDef& d = defs[i];
    const std::string where = (d.source.file.empty() ? std::string("uav") : d.source.file + ":" + std::to_string(d.source.line)) +
                              ": UAV \"" + d.name + "\": ";
    if (i > 0 && defs[i - 1].name == d.name) throw SimError(where + "duplicate name");
    if (!d.pose.xyz_m.allFinite() || !d.pose.rpy_rad.allFinite()) throw SimError(where + "pose is not finite");
    if (!(std::isfinite(d.altitude_m) && d.altitude_m > 0)) throw SimError(where + "altitude must be > 0");
    if (!(std::isfinite(d.speed_mps) && d.speed_mps > 0)) throw SimError(where + "speed must be > 0");
    if (d.waypoints_m.empty()) throw SimError(where + "no waypoints");
    try {
      const CameraSensor check(d.camera);
    } catch (const SimError& e) {
      throw SimError(where + e.what());
    }
    if (!models.count(d.urdf_path)) models.emplace(d.urdf_path, ExtractQuadrotor(model.assets().Urdf(d.urdf_path, where)));
  }
  const std::vector<const TriangleMesh*> obstacle_meshes = internal::ObstacleMeshes(model, "uav sim");

  m.CreateWorld(def.gravity_mps2);
  m.Body(0, btVector3(0, 0, 0), m.Shape<btStaticPlaneShape>(btVector3(0, 0, 1), 0), btTransform::getIdentity(), 0.5,
         kGroupStatic, kGroupUav);
  m.AddObstacles(def, obstacle_meshes, 0.5, kGroupStatic, kGroupUav);
  const double g = -def.gravity_mps2.z();
  for (const UavDef& d : defs) {
    Uav u;
    u.def = d;
    u.model = models.at(d.urdf_path);
    const QuadrotorModel& q = u.model;
    // Collision: a box around the rotor discs (the UAV must not fly into buildings).
    double reach = 0;
    for (const auto& r : q.rotor_B) reach = std::max(reach, std::max(std::abs(r.x()), std::abs(r.y())));
    auto* box = m.Shape<btBoxShape>(btVector3(reach + 0.05, reach + 0.05, 0.03));
    box->setMargin(0.002);
    auto* compound = m.Shape<btCompoundShape>();
    Eigen::Isometry3d X_CoB = Eigen::Isometry3d::Identity();  // base in the CoM body frame
    X_CoB.translation() = -q.com_B;
    compound->addChildShape(ToBt(X_CoB), box);
    Eigen::Isometry3d X_WB = ToIsometry(d.pose);
    Eigen::Isometry3d X_WCo = X_WB;
    X_WCo.translation() = X_WB * q.com_B;
    u.body = m.Body(q.mass_kg, btVector3(q.inertia_kgm2(0, 0), q.inertia_kgm2(1, 1), q.inertia_kgm2(2, 2)), compound,
                    ToBt(X_WCo), 0.5, kGroupUav, kGroupStatic | kGroupUav);
    u.body->setActivationState(DISABLE_DEACTIVATION);
    // Mixer: [T, tau_x, tau_y, tau_z] = A f with rotor positions about the CoM.
    Eigen::Matrix4d A;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d r = q.rotor_B[k] - q.com_B;
      A.col(k) << 1.0, r.y(), -r.x(), q.spin[k] * options.moment_coefficient_m;
    }
    u.mixer_inv = A.inverse();
    if (!u.mixer_inv.allFinite()) throw SimError("uav sim: UAV \"" + d.name + "\": singular rotor layout");
    u.f_max = options.thrust_to_weight * q.mass_kg * g / 4.0;
    u.thrust.fill(q.mass_kg * g / 4.0);
    // Until a reference is set: hold the start, heading and speed of (2.1) with u = 0.
    m.UpdateReference(u, InitialReference(d), 0.0);
    m.uavs.push_back(std::move(u));
  }
}

UavSim::~UavSim() = default;

void UavSim::Impl::Control(Uav& u) {
  const QuadrotorModel& q = u.model;
  const Eigen::Isometry3d X_WCo = FromBt(u.body->getWorldTransform());
  const Eigen::Matrix3d R = X_WCo.linear();
  const Eigen::Vector3d w_W = FromBt(u.body->getAngularVelocity());
  const Eigen::Vector3d w = R.transpose() * w_W;
  const Eigen::Vector3d p = X_WCo * (-q.com_B);  // base origin
  const Eigen::Vector3d v = FromBt(u.body->getLinearVelocity()) + w_W.cross(p - X_WCo.translation());
  const UavReference& ref = u.ref;

  // Position loop.
  const Eigen::Vector3d e_p = ref.p_m - p, e_v = ref.v_mps - v;
  u.z_integral = std::clamp(u.z_integral + e_p.z() * dt, -1.0, 1.0);
  Eigen::Vector3d a_fb(opt.kp_xy_per_s2 * e_p.x() + opt.kd_xy_per_s * e_v.x(),
                       opt.kp_xy_per_s2 * e_p.y() + opt.kd_xy_per_s * e_v.y(),
                       opt.kp_z_per_s2 * e_p.z() + opt.kd_z_per_s * e_v.z() + opt.ki_z_per_s3 * u.z_integral);
  if (a_fb.norm() > opt.max_accel_mps2) a_fb *= opt.max_accel_mps2 / a_fb.norm();
  Eigen::Vector3d F = q.mass_kg * (ref.a_mps2 + a_fb - gravity);
  F.z() = std::max(F.z(), 0.2 * q.mass_kg * -gravity.z());
  const double f_xy = F.head<2>().norm(), f_xy_max = std::tan(opt.max_tilt_rad) * F.z();
  if (f_xy > f_xy_max) F.head<2>() *= f_xy_max / f_xy;
  const Eigen::Vector3d z_d = F.normalized();
  const double thrust = F.dot(R.col(2));

  // Attitude loop (geometric control on SO(3)).
  const Eigen::Vector3d x_c(std::cos(ref.s.psi_rad), std::sin(ref.s.psi_rad), 0);
  const Eigen::Vector3d y_d = z_d.cross(x_c).normalized();
  Eigen::Matrix3d R_d;
  R_d.col(0) = y_d.cross(z_d);
  R_d.col(1) = y_d;
  R_d.col(2) = z_d;
  const Eigen::Vector3d e_R = 0.5 * Vee(R_d.transpose() * R - R.transpose() * R_d);
  const Eigen::Vector3d e_w = w - R.transpose() * Eigen::Vector3d(0, 0, ref.u_radps);
  const Eigen::Vector3d J = q.inertia_kgm2.diagonal();
  const Eigen::Vector3d wn(opt.attitude_wn_radps, opt.attitude_wn_radps, opt.yaw_wn_radps);
  const Eigen::Vector3d K_R = J.cwiseProduct(wn.cwiseProduct(wn));
  const Eigen::Vector3d K_w = 2.0 * opt.attitude_zeta * J.cwiseProduct(wn);
  const Eigen::Vector3d tau = -K_R.cwiseProduct(e_R) - K_w.cwiseProduct(e_w) + w.cross(J.cwiseProduct(w));

  // Mixer, saturation, rotor lag; thrusts and reaction torques as one force
  // and one torque on the body.
  const Eigen::Vector4d f_cmd = u.mixer_inv * Eigen::Vector4d(thrust, tau.x(), tau.y(), tau.z());
  const double alpha = opt.motor_time_constant_s > 0 ? 1.0 - std::exp(-dt / opt.motor_time_constant_s) : 1.0;
  Eigen::Vector3d torque_B = Eigen::Vector3d::Zero();
  double total = 0;
  for (int k = 0; k < 4; ++k) {
    const double fc = std::isfinite(f_cmd[k]) ? std::clamp(f_cmd[k], 0.0, u.f_max) : 0.0;
    u.thrust[k] += alpha * (fc - u.thrust[k]);
    const double f = u.thrust[k];
    total += f;
    torque_B += (q.rotor_B[k] - q.com_B).cross(Eigen::Vector3d(0, 0, f));
    torque_B.z() += q.spin[k] * opt.moment_coefficient_m * f;
  }
  const Eigen::Vector3d force_W = R.col(2) * total - opt.linear_drag_nspm * v;
  const Eigen::Vector3d torque_W = R * torque_B;
  if (!force_W.allFinite() || !torque_W.allFinite()) throw SimError("uav sim: UAV \"" + u.def.name + "\": non-finite control");
  u.body->applyCentralForce(ToBt(force_W));
  u.body->applyTorque(ToBt(torque_W));

  // Gimbal: z of the tilt link along d (in the base frame); the optical axis is its -z.
  Eigen::Vector3d d = R.transpose() * Eigen::Vector3d::UnitZ();
  if (u.def.camera.look_at_m) {
    const Eigen::Vector3d p_g = X_WCo * (q.X_BR.translation() - q.com_B);
    const Eigen::Vector3d to = *u.def.camera.look_at_m - p_g;
    if (to.norm() > 1e-6) d = -(R.transpose() * to).normalized();
  }
  u.tilt = std::clamp(std::asin(std::clamp(d.x(), -1.0, 1.0)), q.tilt_limit_rad[0], q.tilt_limit_rad[1]);
  u.roll = std::clamp(std::atan2(-d.y(), d.z()), q.roll_limit_rad[0], q.roll_limit_rad[1]);
}

void UavSim::Step() {
  Impl& m = *impl_;
  for (Uav& u : m.uavs) m.Control(u);
  m.world->stepSimulation(m.dt, 0);
  m.t += m.dt;
}

void UavSim::SetReference(int i, const planners::UavTrajectoryState& desired, double u_radps) {
  Impl& m = *impl_;
  m.at(i);
  if (!(std::isfinite(desired.x_m) && std::isfinite(desired.y_m) && std::isfinite(desired.psi_rad) &&
        std::isfinite(desired.v_mps) && std::isfinite(desired.h_m) && std::isfinite(u_radps)))
    throw SimError("uav sim: UAV \"" + m.uavs[i].def.name + "\": non-finite reference");
  Impl::UpdateReference(m.uavs[i], desired, u_radps);
}

planners::UavTrajectoryState InitialReference(const UavDef& d) {
  return {d.pose.xyz_m.x(), d.pose.xyz_m.y(), d.pose.rpy_rad.z(), d.speed_mps, d.altitude_m};
}

int UavSim::uav_count() const { return static_cast<int>(impl_->uavs.size()); }
const std::string& UavSim::uav_name(int i) const { return impl_->at(i).def.name; }
const UavDef& UavSim::uav_def(int i) const { return impl_->at(i).def; }
const QuadrotorModel& UavSim::model(int i) const { return impl_->at(i).model; }
const UavReference& UavSim::reference(int i) const { return impl_->at(i).ref; }
double UavSim::time_s() const { return impl_->t; }
double UavSim::dt_s() const { return impl_->dt; }

UavState UavSim::state(int i) const {
  const Uav& u = impl_->at(i);
  const Eigen::Isometry3d X_WCo = FromBt(u.body->getWorldTransform());
  UavState s;
  s.X_WB = X_WCo;
  s.X_WB.translation() = X_WCo * (-u.model.com_B);
  const Eigen::Vector3d w_W = FromBt(u.body->getAngularVelocity());
  s.v_WB = FromBt(u.body->getLinearVelocity()) + w_W.cross(s.X_WB.translation() - X_WCo.translation());
  s.w_B = X_WCo.linear().transpose() * w_W;
  s.thrust_n = u.thrust;
  s.gimbal_roll_rad = u.roll;
  s.gimbal_tilt_rad = u.tilt;
  s.tilt_rad = std::acos(std::clamp(X_WCo.linear()(2, 2), -1.0, 1.0));
  return s;
}

Eigen::Isometry3d UavSim::camera_pose(int i) const {
  const Uav& u = impl_->at(i);
  const QuadrotorModel& q = u.model;
  const Eigen::Isometry3d X_WB = state(i).X_WB;
  return X_WB * q.X_BR * Eigen::AngleAxisd(u.roll, Eigen::Vector3d::UnitX()) * q.X_RT *
         Eigen::AngleAxisd(u.tilt, Eigen::Vector3d::UnitY()) * q.X_TC;
}

std::uint64_t UavSim::state_hash() const {
  internal::Hasher h;
  h.Add(impl_->t);
  for (const Uav& u : impl_->uavs) {
    const btTransform& T = u.body->getWorldTransform();
    for (int i = 0; i < 3; ++i) h.Add(static_cast<double>(T.getOrigin()[i]));
    const btQuaternion qt = T.getRotation();
    for (int i = 0; i < 4; ++i) h.Add(static_cast<double>(qt[i]));
    for (int i = 0; i < 3; ++i) h.Add(static_cast<double>(u.body->getLinearVelocity()[i]));
    for (int i = 0; i < 3; ++i) h.Add(static_cast<double>(u.body->getAngularVelocity()[i]));
    for (double f : u.thrust) h.Add(f);
    h.Add(u.ref.s.x_m);
    h.Add(u.ref.s.y_m);
    h.Add(u.ref.s.psi_rad);
  }
  return h.value();
}

}  // namespace mrsim::sim
