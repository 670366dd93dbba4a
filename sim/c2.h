#pragma once
/// @file
/// The command-and-control vehicle (thesis Sect. 2.2.1, 2.3): every period
/// (1 s) it takes the UAVs' detections and observed cells, keeps the list of
/// known threats (position, type, alive) that the robots receive, and
/// updates the threat map (2.10)–(2.11) with sigma_j = sigma_scale x the
/// attack range of the threat's type (docs/decisions.md, EngagementDef).
///
/// Association: a detection belongs to the nearest known threat of the same
/// type within association_radius_m (its position becomes the running mean
/// of its detections), otherwise it starts a new known threat. A known threat
/// whose cell is observed in dismiss_after consecutive updates without a
/// detection associated to it is dismissed (a false alarm, or a threat that
/// is gone): it stays in the list, flagged, and leaves the map.

#include <Eigen/Core>
#include <array>
#include <span>
#include <vector>

#include "planners/threat_map.h"
#include "sim/camera.h"
#include "sim/world_def.h"

namespace mrsim::sim {

struct C2Options {
  double period_s = 1.0;             ///< Map update period (Sect. 2.2.1).
  double association_radius_m = 0.15;
  double sigma_scale = 0.5;          ///< sigma_j = sigma_scale * attack range of type k_j.
  int rows = 40, cols = 40;          ///< N_ROW x N_COL.
  planners::ThreatMapOptions map;    ///< (2.10) on levels (default) or literally on p.
  int dismiss_after = 3;             ///< Consecutive observed-but-undetected updates; 0: never.
};

/// A threat as known to the C2 vehicle.
struct KnownThreat {
  Eigen::Vector2d p_m = Eigen::Vector2d::Zero();  ///< Mean of the associated detections.
  int type = 1;
  bool alive = true;
  int detections = 0;
  int unseen_streak = 0;   ///< Consecutive updates with its cell observed and no detection.
  bool dismissed = false;  ///< See C2Options::dismiss_after; dismissed threats leave the map.
  double first_seen_s = 0;
  /// The true threat of the first detection (statistics only); -1 if false.
  int truth = -1;
};

class C2Vehicle {
 public:
  /// The map covers the arena of `world`. Throws SimError on bad options.
  C2Vehicle(const WorldDef& world, const C2Options& options = {});

  /// One update at time t_s: associate `detections`, then (2.10)–(2.11)
  /// with `observed` over the alive known threats.
  void Update(double t_s, std::span<const Detection> detections, const planners::CellMask& observed);
  /// Marks known threat i destroyed (it leaves the map's sum in later updates).
  void SetAlive(int i, bool alive);

  const std::vector<KnownThreat>& known_threats() const { return known_; }
  const planners::ThreatMap& threat_map() const { return map_; }
  /// An all-false mask of the map's size.
  planners::CellMask EmptyMask() const;
  const C2Options& options() const { return opt_; }

 private:
  C2Options opt_;
  std::array<double, 3> sigma_{};
  planners::ThreatMap map_;
  std::vector<KnownThreat> known_;
  std::vector<planners::ThreatEstimate> scratch_;
  std::vector<char> hit_scratch_;
};

}  // namespace mrsim::sim
