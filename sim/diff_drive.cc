#include "sim/diff_drive.h"

#include <algorithm>
#include <cmath>

#include "sim/error.h"

namespace mrsim::sim {

DiffDrive::DiffDrive(double r, double L, double max) : r_(r), L_(L), max_(max) {
  if (!(std::isfinite(r) && r > 0 && std::isfinite(L) && L > 0 && std::isfinite(max) && max > 0))
    throw SimError("DiffDrive: wheel radius, axle length and wheel speed limit must be finite and > 0");
}

WheelSpeeds DiffDrive::Inverse(double v, double w) const {
  if (!std::isfinite(v) || !std::isfinite(w)) throw SimError("DiffDrive::Inverse: non-finite command");
  WheelSpeeds s{(v - 0.5 * w * L_) / r_, (v + 0.5 * w * L_) / r_};
  const double m = std::max(std::abs(s.left_radps), std::abs(s.right_radps));
  if (m > max_) {
    s.left_radps *= max_ / m;
    s.right_radps *= max_ / m;
  }
  return s;
}

Eigen::Vector2d DiffDrive::Forward(const WheelSpeeds& s) const {
  return {0.5 * r_ * (s.right_radps + s.left_radps), r_ * (s.right_radps - s.left_radps) / L_};
}

void WheelOdometry::Update(double dl, double dr) {
  // Arc with length ds and turn dtheta: the unicycle step over unit time.
  const double ds = 0.5 * drive_.wheel_radius() * (dr + dl);
  const double dth = drive_.wheel_radius() * (dr - dl) / drive_.axle_length();
  pose_ = planners::IntegrateUnicycle(pose_, ds, dth, 1.0);
}

}  // namespace mrsim::sim
