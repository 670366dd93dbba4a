# An outside project that uses an installed mrsim (docs/planners.md):
#   cmake --install build --prefix /opt/mrsim
#   cmake -S examples/custom_planner -B /tmp/cp -DCMAKE_PREFIX_PATH=/opt/mrsim
#   cmake --build /tmp/cp && /tmp/cp/custom_planner --out /tmp/cp/run
cmake_minimum_required(VERSION 3.20)
project(custom_planner LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(mrsim CONFIG REQUIRED)

add_executable(custom_planner main.cc)
# mrsim::experiments brings mrsim::planners, mrsim::sim and mrsim::render.
target_link_libraries(custom_planner PRIVATE mrsim::experiments)
target_compile_definitions(custom_planner PRIVATE
  MRSIM_PACKAGE_VERSION="${mrsim_VERSION}"
  MRSIM_DEFAULT_WORLD="${mrsim_DATA_DIR}/worlds/rendezvous.world"
  MRSIM_DEFAULT_MODELS_DIR="${mrsim_DATA_DIR}/models")
