#pragma once
/// @file
/// Inline kernels shared by the node-wise cost (vmc.cc) and the swarm-wide
/// batched cost (VmcBatchCost, vmcpso.cc), written with selects instead of
/// branches so that loops over them vectorise. Internal to the planners.

#include <algorithm>
#include <cmath>
#include <numbers>

namespace mrsim::planners::kernels {

/// atan(t) = -t p(t^2) with p = -1 + t^2/3 - t^4/5 + ... - t^20/21 (Horner),
/// for |t| <= tan(15 deg): 11 terms, error < 1e-14.
inline double AtanSeriesPoly(double t2) {
  double p = -1.0 / 21.0;
  p = p * t2 + 1.0 / 19.0;
  p = p * t2 - 1.0 / 17.0;
  p = p * t2 + 1.0 / 15.0;
  p = p * t2 - 1.0 / 13.0;
  p = p * t2 + 1.0 / 11.0;
  p = p * t2 - 1.0 / 9.0;
  p = p * t2 + 1.0 / 7.0;
  p = p * t2 - 1.0 / 5.0;
  p = p * t2 + 1.0 / 3.0;
  return p * t2 - 1.0;
}

/// |wrap(gamma_d - atan2(dy, dx))| = atan2(|u x d|, u . d) with u = (cos
/// gamma_d, sin gamma_d): one term of (4.31)'s gamma_err sum, by FastAtan2's
/// reduction (vmc.h).
inline double ChordAngleError(double dx, double dy, double ux, double uy) {
  constexpr double kPi = std::numbers::pi;
  constexpr double kTan15 = 0.2679491924311227, kSqrt3 = 1.7320508075688772;
  const double c = std::abs(ux * dy - uy * dx);  // |sin| part, >= 0
  const double d = ux * dx + uy * dy;            // cos part
  const double ad = std::abs(d);
  const double hi = std::max(c, ad), lo = std::min(c, ad);
  double t = lo / std::max(hi, 1e-300);
  const bool red = t > kTan15;
  const double tr = (kSqrt3 * t - 1.0) / (kSqrt3 + t);
  t = red ? tr : t;
  const double t2 = t * t;
  const double p = AtanSeriesPoly(t2);
  double a = (red ? kPi / 6.0 : 0.0) - p * t;
  a = c > ad ? kPi / 2.0 - a : a;
  return d < 0.0 ? kPi - a : a;
}

/// The separation risk's reach (CostWeights::kSeparation): a sample adds a
/// term only when its squared distance to the teammate is at most far2, and
/// the screening keeps every sample within `loose` of the teammate's
/// approximate position (a margin far above the approximation's error).
struct SeparationReach {
  double far2, loose;
};
inline SeparationReach ReachOf(double separation_m) {
  return {separation_m * separation_m * (1.0 + 1e-9), separation_m * (1.0 + 1e-6) + 1e-6 * (1.0 + separation_m)};
}

/// One sample's separation term max(0, 1/d - 1/separation), d = |(ex, ey)|
/// floored at 1 mm.
inline double SeparationTerm(double ex, double ey, double inv_sep) {
  return std::max(0.0, 1.0 / std::max(1e-3, std::hypot(ex, ey)) - inv_sep);
}

}  // namespace mrsim::planners::kernels
