# GoogleTest suite, one file per source file, mirroring the code layout.
function(mrsim_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE mrsim_experiments GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE MRSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                              MRSIM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  mrsim_target_options(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

mrsim_add_test(planners_test
  planners/lgl_test.cc
  planners/pso_test.cc
  planners/clearance_test.cc
  planners/vmc_test.cc
  planners/vmcpso_test.cc
  planners/vmcpso_polish_test.cc
  planners/grid_path_test.cc
  planners/ray_path_test.cc
  planners/dec_vmcpso_test.cc
  planners/tracking_test.cc
  planners/cbba_test.cc
  planners/separation_test.cc
  planners/pair_refinement_test.cc
  planners/threat_map_test.cc
)
mrsim_add_test(experiments_test
  experiments/plan_problem_test.cc
  experiments/cli_test.cc
  experiments/cli_cbba_test.cc
  experiments/cli_run_test.cc
)
mrsim_add_test(exp_test
  experiments/run_support_test.cc
  experiments/cli_exp_test.cc
  experiments/episode_farm_test.cc
)
add_dependencies(exp_test mrsim)  # cli_exp_test runs the CLI
# The episode farm across MPI ranks (docs/mpi.md): mpirun with 1-3 ranks on
# this machine (oversubscribed; as root OpenMPI needs the two ALLOW variables).
# Builds without MPI do not register it.
if(MRSIM_MPI)
  add_executable(farm_mpi_test experiments/episode_farm_mpi_test.cc)
  target_link_libraries(farm_mpi_test PRIVATE GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_definitions(farm_mpi_test PRIVATE MRSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" MRSIM_BINARY_DIR="${PROJECT_BINARY_DIR}"
                                                   MRSIM_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  mrsim_target_options(farm_mpi_test)
  add_dependencies(farm_mpi_test mrsim)
  # Registered from the source (gtest_add_tests), so that the environment is one list property.
  gtest_add_tests(TARGET farm_mpi_test SOURCES experiments/episode_farm_mpi_test.cc TEST_LIST _mrsim_farm_tests)
  set_tests_properties(${_mrsim_farm_tests} PROPERTIES TIMEOUT 600 ENVIRONMENT
    "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_btl_vader_single_copy_mechanism=none")
endif()
mrsim_add_test(sim_test
  sim/bullet_physics_test.cc
  sim/geometry_test.cc
  sim/kinematic_physics_test.cc
  sim/physics_test.cc
  sim/world_file_test.cc
  sim/world_generator_test.cc
  sim/sdformat_compat_test.cc
  sim/parse_test.cc
  sim/urdf_model_test.cc
  sim/mesh_test.cc
  sim/diff_drive_test.cc
  sim/world_def_test.cc
  sim/world_test.cc
)
add_dependencies(sim_test mrsim)  # world_file_test runs the CLI
# Optional: libsdformat12 (Debian libsdformat-dev) checks worlds/ in Gazebo's parser.
find_package(sdformat12 QUIET)
if(sdformat12_FOUND)
  target_link_libraries(sim_test PRIVATE sdformat12::sdformat12)
  target_compile_definitions(sim_test PRIVATE MRSIM_HAVE_SDFORMAT)
endif()
mrsim_add_test(render_test
  render/camera_test.cc
  render/cli_render_test.cc
  render/colormap_test.cc
  render/font_test.cc
  render/gl_context_test.cc
  render/image_test.cc
  render/renderer_test.cc
  render/recorder_test.cc
  render/scene_test.cc
  render/label_layout_test.cc
  render/video_test.cc
)
add_dependencies(render_test mrsim)  # cli_render_test runs the CLI
# Video and snapshot options of the filming commands (experiments/film.h).
mrsim_add_test(film_test experiments/film_test.cc)
add_dependencies(film_test mrsim)  # it runs the CLI and decodes the videos with ffprobe
# Visibility maps: the sweep against closed forms and against FCL ray casting.
mrsim_add_test(visibility_test
  planners/visibility_test.cc
  planners/outline_visibility_test.cc
  sim/visibility_agreement_test.cc
  experiments/cli_exp_visibility_test.cc
)
add_dependencies(visibility_test mrsim)  # cli_exp_visibility_test runs the CLI
# Engagement model, EPO scenario (point physics, EPO team), EPO and `mrsim exp epo`.
mrsim_add_test(epo_test
  sim/engagement_test.cc
  sim/epo_scenario_test.cc
  sim/point_physics_test.cc
  planners/epo_test.cc
  planners/epo_team_test.cc
  experiments/cli_exp_epo_test.cc
)
add_dependencies(epo_test mrsim)  # cli_exp_epo_test runs the CLI
# Surveillance: UAVs, gimbal cameras, the C2 vehicle's threat map.
mrsim_add_test(surveillance_test
  sim/uav_test.cc
  sim/camera_test.cc
  experiments/cli_exp_surveillance_test.cc
)
add_dependencies(surveillance_test mrsim)  # cli_exp_surveillance_test runs the CLI
# The mutant list of `make mutation` still matches the sources (patterns found
# exactly once); the mutation run itself is `make mutation`, not part of ctest.
find_program(MRSIM_PYTHON3 python3)
if(MRSIM_PYTHON3)
  add_test(NAME MutationList.PatternsMatchTheSources
           COMMAND ${MRSIM_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/mutation/mutate.py --check)
endif()
# Robustness: semantic world checks, the bad-input corpus (tests/testdata/bad),
# limits on JSON and XML input.
mrsim_add_test(robustness_test
  sim/world_validate_test.cc
  experiments/bad_inputs_test.cc
)
add_dependencies(robustness_test mrsim)  # bad_inputs_test runs the CLI
# The integrated engagement mission: rules, behaviours, generator, CLI.
mrsim_add_test(engagement_test
  experiments/engagement_test.cc
  experiments/engagement_behaviours_test.cc
)
add_dependencies(engagement_test mrsim)  # engagement_test runs the CLI
# Learning (thesis Ch. 5): basis, GQ/TDC, diffusion, Baird's counterexample.
mrsim_add_test(marl_test planners/marl_test.cc planners/marl_rewards_test.cc)
# The learner on the engagement mission: the team's step reports, `mrsim exp
# marl`, `mrsim run --policy weights.json`.
mrsim_add_test(marl_exp_test experiments/marl_exp_test.cc)
add_dependencies(marl_exp_test mrsim)  # marl_exp_test runs the CLI
# Trajectory planners behind one interface (docs/planners.md): the interface,
# the built-ins, OMPL's planners, `mrsim run --planner`, `mrsim exp planner-arena`
# and `mrsim exp planner-reliability`.
mrsim_add_test(trajectory_planner_test
  planners/trajectory_planner_test.cc
  planners_ompl/ompl_planners_test.cc
  experiments/planner_arena_test.cc
  experiments/planner_reliability_test.cc
)
add_dependencies(trajectory_planner_test mrsim)  # planner_arena_test runs the CLI
# The installed package: cmake --install into a temporary prefix, then the
# outside project examples/custom_planner configured, built and run against it.
add_test(NAME InstalledPackage.CustomPlannerExample
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${PROJECT_BINARY_DIR}/install_test -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 -DCOMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}
                 -P ${PROJECT_SOURCE_DIR}/tests/install/custom_planner_example.cmake)
set_tests_properties(InstalledPackage.CustomPlannerExample PROPERTIES TIMEOUT 900)
# The documentation (docs/testing.md, "The documentation"): the example shell
# blocks of README.md and docs/*.md run as shown (one test per page), their
# links resolve, every command's options are in its --help.
if(MRSIM_PYTHON3)
  set(_mrsim_check_docs ${PROJECT_SOURCE_DIR}/tests/docs/check_docs.py)
  set(_mrsim_doc_timeout 120)  # per example block [s]
  if(MRSIM_SANITIZE OR MRSIM_FUZZ)
    set(_mrsim_doc_timeout 900)
  endif()
  set(_mrsim_doc_python ${MRSIM_PYTHON3})
  if(Python_EXECUTABLE)
    set(_mrsim_doc_python ${Python_EXECUTABLE})  # the interpreter the module is built for
  endif()
  file(GLOB _mrsim_docs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/*.md)
  foreach(doc ${PROJECT_SOURCE_DIR}/README.md ${_mrsim_docs})
    get_filename_component(name ${doc} NAME_WE)
    add_test(NAME Docs.Examples.${name}
             COMMAND ${MRSIM_PYTHON3} ${_mrsim_check_docs} examples --repo ${PROJECT_SOURCE_DIR}
                     --build ${PROJECT_BINARY_DIR} --timeout ${_mrsim_doc_timeout} --python ${_mrsim_doc_python} ${doc})
    set_tests_properties(Docs.Examples.${name} PROPERTIES TIMEOUT 1800)
  endforeach()
  add_test(NAME Docs.Links COMMAND ${MRSIM_PYTHON3} ${_mrsim_check_docs} links --repo ${PROJECT_SOURCE_DIR}
                                   ${PROJECT_SOURCE_DIR}/README.md ${_mrsim_docs})
  add_test(NAME Docs.Help COMMAND ${MRSIM_PYTHON3} ${_mrsim_check_docs} help --repo ${PROJECT_SOURCE_DIR}
                                  --mrsim $<TARGET_FILE:mrsim>)
  add_test(NAME Docs.CheckerSelfTest COMMAND ${MRSIM_PYTHON3} ${_mrsim_check_docs} selftest)
endif()
