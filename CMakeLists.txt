cmake_minimum_required(VERSION 3.20)
project(mrsim VERSION 0.1.0 LANGUAGES CXX)

# mrsim: a physics-based 3-D testbed for heterogeneous multi-robot systems.
# Layers (docs/architecture.md): planners (Eigen only) <- sim <- render <- experiments.

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(MRSIM_NATIVE "Compile for the build machine's CPU (-march=native)" OFF)
# x86-64-v3 (AVX2 + FMA) when the building machine has it: the planners'
# swarm products and path loops run about twice as fast. Builds and tests run
# on the same machine here; pass -DMRSIM_X86_64_V3=OFF for a portable binary.
set(_mrsim_v3_default OFF)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND EXISTS /proc/cpuinfo)
  file(READ /proc/cpuinfo _mrsim_cpuinfo LIMIT 65536)
  if(_mrsim_cpuinfo MATCHES " avx2 " AND _mrsim_cpuinfo MATCHES " fma " AND _mrsim_cpuinfo MATCHES " bmi2 ")
    set(_mrsim_v3_default ON)
  endif()
endif()
option(MRSIM_X86_64_V3 "Compile for x86-64-v3 (AVX2, FMA)" ${_mrsim_v3_default})
option(MRSIM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MRSIM_BUILD_BENCH "Build the Google Benchmark programs" ON)
# Warnings are errors in the normal build. The sanitizer and fuzzing builds
# turn this off: GCC 12 with -fsanitize=address,undefined reports a false
# maybe-uninitialized inside std::function under <regex>, and clang warns
# where GCC does not.
option(MRSIM_WERROR "Treat warnings as errors" ON)
# make test-asan: AddressSanitizer + UndefinedBehaviorSanitizer on every target.
option(MRSIM_SANITIZE "Build with -fsanitize=address,undefined" OFF)
# make fuzz: libFuzzer targets under tests/fuzz (clang only; implies the sanitizers).
option(MRSIM_FUZZ "Build the libFuzzer targets (needs clang)" OFF)

if(MRSIM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MRSIM_FUZZ needs clang: CXX=clang++ cmake -DMRSIM_FUZZ=ON ... (make fuzz does this)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
elseif(MRSIM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings are errors on our own code only (never on third-party headers,
# which are included as SYSTEM by their imported targets).
function(mrsim_target_options target)
  # -fno-math-errno: nothing reads errno, and sqrt can then vectorise.
  # -fno-trapping-math: nothing traps on floating-point exceptions, so GCC may
  # turn comparisons and selects in loops into vector blends (the planners'
  # swarm-wide cost loops); values are unchanged.
  target_compile_options(${target} PRIVATE -Wall -Wextra -fno-math-errno -fno-trapping-math)
  if(MRSIM_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(MRSIM_NATIVE)
    target_compile_options(${target} PRIVATE -march=native)
  elseif(MRSIM_X86_64_V3)
    target_compile_options(${target} PRIVATE -march=x86-64-v3)
  endif()
  # Headers by full path from the repo root; installed under include/mrsim (cmake/install.cmake).
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/mrsim>)
endfunction()

# The Python bindings (python/, docs/python.md): on by default when pybind11
# and Debian's python3 with numpy are found; off in the sanitizer and fuzzing
# builds (a sanitized module would need the sanitizer runtime preloaded into
# python3).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "python3 the bindings are built for and tested with")
endif()
set(_mrsim_python_default OFF)
if(NOT MRSIM_SANITIZE AND NOT MRSIM_FUZZ)
  find_package(Python 3 QUIET COMPONENTS Interpreter Development.Module NumPy)
  if(Python_FOUND)
    find_package(pybind11 2.10 CONFIG QUIET)
    if(pybind11_FOUND)
      set(_mrsim_python_default ON)
    endif()
  endif()
endif()
option(MRSIM_PYTHON "Build the pybind11 module into build/python/mrsim" ${_mrsim_python_default})

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
# MPI for the episode farms of `mrsim exp ... --mpi` (docs/mpi.md): on by
# default when found, off in the sanitizer and fuzzing builds (OpenMPI's own
# allocations would be reported as leaks). Without it the commands run on
# threads alone and refuse --mpi.
set(_mrsim_mpi_default OFF)
if(NOT MRSIM_SANITIZE AND NOT MRSIM_FUZZ)
  set(MPI_CXX_SKIP_MPICXX TRUE)  # the C API only: the C++ bindings are deprecated
  find_package(MPI QUIET COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    set(_mrsim_mpi_default ON)
  endif()
endif()
option(MRSIM_MPI "Farm experiment episodes across MPI ranks (--mpi)" ${_mrsim_mpi_default})
if(MRSIM_MPI)
  set(MPI_CXX_SKIP_MPICXX TRUE)
  find_package(MPI REQUIRED COMPONENTS CXX)
endif()

add_subdirectory(planners)
add_subdirectory(planners_ompl)
add_subdirectory(sim)
add_subdirectory(render)
add_subdirectory(experiments)
include(cmake/install.cmake)

if(MRSIM_BUILD_TESTS)
  enable_testing()
endif()
if(MRSIM_PYTHON)
  add_subdirectory(python)
endif()

if(MRSIM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
# The fuzz targets: libFuzzer programs with MRSIM_FUZZ, and in every test
# build the same entry points as corpus-replay tests (no clang needed).
if(MRSIM_FUZZ OR MRSIM_BUILD_TESTS)
  add_subdirectory(tests/fuzz)
endif()
