# mrsim_planners_ompl: OMPL's RRT* and BIT* behind planners/trajectory_planner.h
# (docs/planners.md). Its own target so that mrsim_planners stays Eigen-only.
# Debian's omplConfig.cmake (libompl-dev) defines variables, not targets, and
# its OMPL_LIBRARIES names a libboost_system.so that Debian 12 does not ship:
# link libompl.so alone (it carries its Boost and ODE dependencies itself).
find_package(ompl CONFIG REQUIRED)
find_library(MRSIM_OMPL_LIBRARY NAMES ompl PATHS ${OMPL_LIBRARY_DIR} NO_DEFAULT_PATH REQUIRED)

add_library(mrsim_planners_ompl STATIC ompl_planners.cc)
target_include_directories(mrsim_planners_ompl SYSTEM PRIVATE ${OMPL_INCLUDE_DIR})
target_link_libraries(mrsim_planners_ompl PUBLIC mrsim_planners PRIVATE ${MRSIM_OMPL_LIBRARY})
mrsim_target_options(mrsim_planners_ompl)
