# mrsim_planners: pure algorithms on Eigen. No Bullet, FCL, GL, files or clocks.
add_library(mrsim_planners STATIC
  lgl.cc
  pso.cc
  grid_path.cc
  ray_path.cc
  clearance.cc
  vmc.cc
  vmcpso.cc
  trajectory_planner.cc
  dec_vmcpso.cc
  tracking.cc
  cbba.cc
  visibility.cc
  outline_visibility.cc
  epo.cc
  parallel.cc
  team/policy.cc
  team/assignment.cc
  team/behaviours.cc
  team/engagement.cc
  team/epo_team.cc
  team/moving_target.cc
  team/rendezvous.cc
  team/path_tracking.cc
  limit_cycle.cc
  threat_map.cc
  marl/features.cc
  marl/gq.cc
  marl/diffusion.cc
  marl/learned_policy.cc
  marl/rewards.cc
  marl/team_learner.cc
)
target_link_libraries(mrsim_planners PUBLIC Eigen3::Eigen)
mrsim_target_options(mrsim_planners)
