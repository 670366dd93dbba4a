#include "planners/team/assignment.h"

namespace mrsim::planners::team {

std::vector<std::vector<int>> AssignThreats(const std::vector<UgvObservation>& robots,
                                            const std::vector<ThreatObservation>& threats,
                                            const CbbaSettings& settings) {
  std::vector<CbbaAgentSpec> agents;
  std::vector<int> agent_robot;
  for (size_t i = 0; i < robots.size(); ++i) {
    if (!robots[i].alive) continue;
    agents.push_back({static_cast<int>(i), robots[i].type, Eigen::Vector2d(robots[i].pose.x, robots[i].pose.y)});
    agent_robot.push_back(static_cast<int>(i));
  }
  std::vector<CbbaTaskSpec> tasks;
  std::vector<int> task_threat;
  for (size_t j = 0; j < threats.size(); ++j) {
    if (!threats[j].alive) continue;
    tasks.push_back({static_cast<int>(j), threats[j].type, threats[j].p_m});
    task_threat.push_back(static_cast<int>(j));
  }
  std::vector<std::vector<int>> paths(robots.size());
  if (agents.empty() || tasks.empty()) return paths;
  // Fully connected and lossless (Sect. 2.2): the auction draws nothing.
  Rng unused(0);
  const CbbaResult r = RunCbba(agents, tasks, settings, CbbaNetwork::Full(static_cast<int>(agents.size())), unused);
  for (size_t a = 0; a < agents.size(); ++a)
    for (int t : r.paths[a]) paths[agent_robot[a]].push_back(task_threat[t]);
  return paths;
}

}  // namespace mrsim::planners::team
