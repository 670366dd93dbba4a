# Fuzz targets (tests/fuzz/README.md). Each fuzz_*.cc defines
# LLVMFuzzerTestOneInput; it is built
# - with MRSIM_FUZZ (clang): as a libFuzzer program, `make fuzz` runs it;
# - in every test build: linked with replay_main.cc as a plain program that
#   feeds it the seed corpus and the kept regression inputs (ctest, no clang).
set(MRSIM_FUZZ_TARGETS world urdf mesh plan cbba visibility)
set(MRSIM_FUZZ_INPUT_SOURCES
  ${PROJECT_SOURCE_DIR}/experiments/json_input.cc
  ${PROJECT_SOURCE_DIR}/experiments/plan_problem.cc
  ${PROJECT_SOURCE_DIR}/experiments/cbba_instance.cc)

if(MRSIM_FUZZ)
  # Only sim, planners and the JSON readers: the fuzz build compiles no GL.
  add_library(mrsim_fuzz_inputs STATIC ${MRSIM_FUZZ_INPUT_SOURCES})
  target_link_libraries(mrsim_fuzz_inputs PUBLIC mrsim_sim mrsim_planners nlohmann_json::nlohmann_json)
  mrsim_target_options(mrsim_fuzz_inputs)
endif()

foreach(t ${MRSIM_FUZZ_TARGETS})
  if(MRSIM_FUZZ)
    add_executable(fuzz_${t} fuzz_${t}.cc)
    target_link_libraries(fuzz_${t} PRIVATE mrsim_fuzz_inputs)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${t} fuzz_${t}.cc replay_main.cc)
    target_link_libraries(fuzz_${t} PRIVATE mrsim_experiments)
    add_test(NAME fuzz_replay_${t}
             COMMAND fuzz_${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t})
    set_tests_properties(fuzz_replay_${t} PROPERTIES TIMEOUT 300)
  endif()
  target_compile_definitions(fuzz_${t} PRIVATE MRSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  mrsim_target_options(fuzz_${t})
endforeach()
