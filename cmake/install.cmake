# `cmake --install build --prefix P`: headers under P/include/mrsim, the static
# libraries, the `mrsim` program, the models, worlds and plot scripts under
# P/share/mrsim, and a CMake package (P/lib/cmake/mrsim) so that an outside
# project does find_package(mrsim CONFIG REQUIRED) and links mrsim::planners,
# mrsim::planners_ompl, mrsim::sim, mrsim::render or mrsim::experiments
# (docs/planners.md, examples/custom_planner/).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(_mrsim_libs mrsim_planners mrsim_planners_ompl mrsim_sim mrsim_render mrsim_experiments)
foreach(_t ${_mrsim_libs})
  string(REPLACE "mrsim_" "" _export_name ${_t})
  set_target_properties(${_t} PROPERTIES EXPORT_NAME ${_export_name})
endforeach()
install(TARGETS ${_mrsim_libs} EXPORT mrsimTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/mrsim)
install(TARGETS mrsim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(_dir planners planners_ompl sim render experiments)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${_dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/mrsim/${_dir}
          FILES_MATCHING PATTERN "*.h" PATTERN "bench" EXCLUDE PATTERN "plots" EXCLUDE PATTERN "problems" EXCLUDE)
endforeach()
install(DIRECTORY ${PROJECT_SOURCE_DIR}/models ${PROJECT_SOURCE_DIR}/worlds DESTINATION ${CMAKE_INSTALL_DATADIR}/mrsim)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/experiments/plots DESTINATION ${CMAKE_INSTALL_DATADIR}/mrsim)

set(MRSIM_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/mrsim)
install(EXPORT mrsimTargets NAMESPACE mrsim:: DESTINATION ${MRSIM_INSTALL_CMAKEDIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/mrsimConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/mrsimConfig.cmake
                              INSTALL_DESTINATION ${MRSIM_INSTALL_CMAKEDIR}
                              PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/mrsimConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/mrsimConfig.cmake ${PROJECT_BINARY_DIR}/mrsimConfigVersion.cmake
        DESTINATION ${MRSIM_INSTALL_CMAKEDIR})
# Consumers compile Eigen's fixed-size types with the same alignment as these
# libraries: the instruction set they were built for goes with the installed targets.
if(MRSIM_NATIVE)
  target_compile_options(mrsim_planners INTERFACE $<INSTALL_INTERFACE:-march=native>)
elseif(MRSIM_X86_64_V3)
  target_compile_options(mrsim_planners INTERFACE $<INSTALL_INTERFACE:-march=x86-64-v3>)
endif()
# A sanitizer build's libraries call into the sanitizer runtimes: programs
# linking the installed targets link those runtimes too.
if(MRSIM_SANITIZE)
  target_link_options(mrsim_planners INTERFACE $<INSTALL_INTERFACE:-fsanitize=address,undefined>)
endif()
