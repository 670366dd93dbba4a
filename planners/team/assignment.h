#pragma once
/// @file
/// Task assignment of threats to ground robots (thesis Sect. 3.1): the live
/// robots auction the live threats with CBBA (planners/cbba.h, path score
/// (3.6) with the scoring matrix M) on a fully connected, lossless network,
/// so the auction draws nothing random. Shared by every team that assigns
/// threats (the EPO drive-and-engage team, the engagement mission).

#include <vector>

#include "planners/cbba.h"
#include "planners/team/policy.h"

namespace mrsim::planners::team {

/// CBBA paths: for each robot (index into `robots`) the indices into
/// `threats` of its tasks in path order. Dead robots (alive = false) and
/// dead threats take no part; a dead robot's path is empty. Agents are the
/// live robots in index order (id = robot index), tasks the live threats in
/// index order (id = threat index), so ties break by index.
std::vector<std::vector<int>> AssignThreats(const std::vector<UgvObservation>& robots,
                                            const std::vector<ThreatObservation>& threats,
                                            const CbbaSettings& settings);

}  // namespace mrsim::planners::team
