# ctest InstalledPackage.CustomPlannerExample: install the build tree into a
# temporary prefix, configure, build and run examples/custom_planner against
# it (its own planner drives the rendezvous world; a broken plug-in is a
# reported failure, exit 1), and check the versions agree.
# Arguments: BUILD_DIR SOURCE_DIR WORK_DIR CXX_COMPILER [COMPILER_LAUNCHER].
function(run_checked)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(last_out "${out}" PARENT_SCOPE)
  set(last_err "${err}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
run_checked(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
foreach(f lib/cmake/mrsim/mrsimConfig.cmake lib/cmake/mrsim/mrsimConfigVersion.cmake
          include/mrsim/planners/trajectory_planner.h share/mrsim/worlds/rendezvous.world bin/mrsim)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()
set(launcher "")
if(COMPILER_LAUNCHER)
  set(launcher -DCMAKE_CXX_COMPILER_LAUNCHER=${COMPILER_LAUNCHER})
endif()
run_checked(${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples/custom_planner -B ${WORK_DIR}/build
            -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=${CXX_COMPILER} ${launcher})
run_checked(${CMAKE_COMMAND} --build ${WORK_DIR}/build)

# Its own planner drives every robot to the rendezvous.
run_checked(${WORK_DIR}/build/custom_planner --kinematic --out ${WORK_DIR}/run)
file(READ ${WORK_DIR}/run/summary.json summary)
string(JSON planner GET "${summary}" planner)
if(NOT planner STREQUAL "two-leg")
  message(FATAL_ERROR "summary.json planner is \"${planner}\", expected two-leg")
endif()
string(JSON n LENGTH "${summary}" robots)
math(EXPR last "${n} - 1")
foreach(i RANGE ${last})
  string(JSON t TYPE "${summary}" robots ${i} arrival_time_s)
  if(NOT t STREQUAL "NUMBER")
    message(FATAL_ERROR "robot ${i} did not arrive:\n${summary}")
  endif()
endforeach()

# The installed program reads the installed models and plot scripts, not
# the source tree it was built from.
run_checked(${prefix}/bin/mrsim --paths)
foreach(kind models plots)
  string(REGEX MATCH "${kind}: [^\n]+" line "${last_out}")
  if(NOT "${line}" STREQUAL "${kind}: ${prefix}/share/mrsim/${kind}")
    message(FATAL_ERROR "installed mrsim reads ${kind} from \"${line}\", expected ${prefix}/share/mrsim/${kind}")
  endif()
endforeach()

# The version in the package is the program's.
run_checked(${prefix}/bin/mrsim --version)
string(STRIP "${last_out}" program_version)
run_checked(${WORK_DIR}/build/custom_planner --kinematic --out ${WORK_DIR}/run2)
string(REGEX MATCH "built against mrsim [^\n]+" built "${last_err}")
if(NOT "${built}" STREQUAL "built against ${program_version}")
  message(FATAL_ERROR "\"${built}\" does not match \"${program_version}\"")
endif()

# Broken plug-ins: a reported failure (exit 1) that says what is wrong.
foreach(kind nan building)
  execute_process(COMMAND ${WORK_DIR}/build/custom_planner --kinematic --broken ${kind} --out ${WORK_DIR}/broken
                  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
  if(kind STREQUAL "nan")
    set(expect "planner \"broken\" failed for robot ugv1: invalid path: sample 1 has a non-finite value")
  else()
    set(expect "planner \"broken\" failed for robot ugv1: invalid path: the path passes through an obstacle at")
  endif()
  string(FIND "${err}" "${expect}" at)
  if(NOT rc EQUAL 1 OR at EQUAL -1)
    message(FATAL_ERROR "--broken ${kind}: exit ${rc}, expected 1 and \"${expect}\"; stderr:\n${err}")
  endif()
endforeach()
message(STATUS "custom_planner example: built and run against ${prefix}")
