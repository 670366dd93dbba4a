# The `mrsim` CLI, experiment programs and benchmarks.
add_library(mrsim_experiments STATIC
  plan_problem.cc
  json_input.cc
  cli_plan.cc
  cli_cbba.cc
  cbba_instance.cc
  cli_run.cc
  cli_world.cc
  cli_render.cc
  film.cc
  cli_exp.cc
  cli_exp_visibility.cc
  visibility_maps.cc
  cli_exp_epo.cc
  cli_exp_surveillance.cc
  cli_exp_vmcpso_table.cc
  cli_exp_moving_target.cc
  run_support.cc
  missions.h
  rendezvous_mission.cc
  moving_target_mission.cc
  engagement_mission.cc
  cli_exp_engagement.cc
  cli_exp_marl.cc
  marl_weights.cc
  planner_support.cc
  cli_exp_planner_arena.cc
  planner_reliability.cc
  cli_exp_planner_reliability.cc
  episode_farm.cc
)
target_link_libraries(mrsim_experiments PUBLIC mrsim_planners mrsim_planners_ompl mrsim_sim mrsim_render nlohmann_json::nlohmann_json)
mrsim_target_options(mrsim_experiments)
target_compile_definitions(mrsim_experiments PRIVATE
  MRSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MRSIM_PLOTS_DIR="${PROJECT_SOURCE_DIR}/experiments/plots"
  MRSIM_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
if(MRSIM_MPI)  # the farm's MPI backend (episode_farm.cc only)
  target_link_libraries(mrsim_experiments PRIVATE MPI::MPI_CXX)
  set_source_files_properties(episode_farm.cc PROPERTIES COMPILE_DEFINITIONS MRSIM_WITH_MPI)
endif()

add_executable(mrsim main.cc)
target_link_libraries(mrsim PRIVATE mrsim_experiments)
target_compile_definitions(mrsim PRIVATE MRSIM_VERSION="${PROJECT_VERSION}")
mrsim_target_options(mrsim)
set_target_properties(mrsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

if(MRSIM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_executable(mrsim_bench
    bench/bench_main.cc
    bench/planners_bench.cc
    bench/sim_bench.cc
    bench/render_bench.cc
    bench/visibility_bench.cc
    bench/epo_bench.cc
    bench/surveillance_bench.cc
    bench/engagement_bench.cc
  )
  target_link_libraries(mrsim_bench PRIVATE mrsim_experiments benchmark::benchmark)
  target_compile_definitions(mrsim_bench PRIVATE MRSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  mrsim_target_options(mrsim_bench)
  set_target_properties(mrsim_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
endif()
