#include "sim/c2.h"

#include <cmath>
#include <limits>

#include "sim/error.h"

namespace mrsim::sim {

namespace {
const C2Options& Checked(const C2Options& o) {
  if (!(std::isfinite(o.period_s) && o.period_s > 0)) throw SimError("C2: period_s must be > 0");
  if (!(std::isfinite(o.association_radius_m) && o.association_radius_m >= 0))
    throw SimError("C2: association_radius_m must be >= 0");
  if (!(std::isfinite(o.sigma_scale) && o.sigma_scale > 0)) throw SimError("C2: sigma_scale must be > 0");
  if (o.dismiss_after < 0) throw SimError("C2: dismiss_after must be >= 0");
  if (o.rows < 1 || o.cols < 1 || o.rows > 4096 || o.cols > 4096) throw SimError("C2: grid rows and cols in [1, 4096]");
  return o;
}
}  // namespace

C2Vehicle::C2Vehicle(const WorldDef& world, const C2Options& options)
    : opt_(Checked(options)), map_(world.arena_min_m, world.arena_max_m, options.rows, options.cols, options.map) {
  for (int k = 0; k < 3; ++k) {
    sigma_[k] = opt_.sigma_scale * world.mission.engagement.threat_types[k].attack_range_m;
    if (!(std::isfinite(sigma_[k]) && sigma_[k] > 0)) throw SimError("C2: threat attack ranges must be > 0");
  }
}

planners::CellMask C2Vehicle::EmptyMask() const { return planners::CellMask::Constant(map_.rows(), map_.cols(), false); }

void C2Vehicle::SetAlive(int i, bool alive) {
  if (i < 0 || i >= static_cast<int>(known_.size())) throw SimError("C2: known threat index out of range");
  known_[i].alive = alive;
}

void C2Vehicle::Update(double t_s, std::span<const Detection> detections, const planners::CellMask& observed) {
  std::vector<char>& hit = hit_scratch_;
  hit.assign(known_.size(), 0);
  for (const Detection& d : detections) {
    if (!d.p_m.allFinite() || d.type < 1 || d.type > 3) throw SimError("C2: bad detection");
    int best = -1;
    double best_d = opt_.association_radius_m;
    for (size_t i = 0; i < known_.size(); ++i) {
      if (known_[i].type != d.type || known_[i].dismissed) continue;
      const double dist = (known_[i].p_m - d.p_m.head<2>()).norm();
      if (dist <= best_d) {
        best_d = dist;
        best = static_cast<int>(i);
      }
    }
    if (best < 0) {
      KnownThreat k;
      k.p_m = d.p_m.head<2>();
      k.type = d.type;
      k.detections = 1;
      k.first_seen_s = t_s;
      k.truth = d.truth;
      known_.push_back(k);
      hit.push_back(1);
    } else {
      hit[best] = 1;
      KnownThreat& k = known_[best];
      ++k.detections;
      k.p_m += (d.p_m.head<2>() - k.p_m) / k.detections;
    }
  }
  for (size_t i = 0; i < known_.size(); ++i) {
    KnownThreat& k = known_[i];
    if (k.dismissed || hit[i]) {
      k.unseen_streak = 0;
      continue;
    }
    const Eigen::Vector2i cell = map_.CellOf(k.p_m);
    if (!observed(cell.x(), cell.y())) continue;
    if (++k.unseen_streak >= opt_.dismiss_after && opt_.dismiss_after > 0) k.dismissed = true;
  }
  scratch_.clear();
  for (const KnownThreat& k : known_)
    if (k.alive && !k.dismissed) scratch_.push_back({k.p_m, sigma_[k.type - 1]});
  map_.Update(observed, scratch_);
}

}  // namespace mrsim::sim
