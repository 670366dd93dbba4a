# mrsim_sim: world files, URDF, meshes, Bullet physics, FCL geometry (docs/architecture.md).
# Never includes render/ or GL.
find_package(PkgConfig REQUIRED)
# Bullet: the double-precision build only (docs/dependencies.md: mixing the float
# libraries with BT_USE_DOUBLE_PRECISION links and returns wrong numbers).
# pkg-config's Cflags carry -DBT_USE_DOUBLE_PRECISION, so the define is
# PUBLIC through the imported target; sim/internal/bullet_convert.h static_asserts it.
pkg_check_modules(MRSIM_BULLET REQUIRED IMPORTED_TARGET bullet-float64)
pkg_check_modules(MRSIM_URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
pkg_check_modules(MRSIM_ASSIMP REQUIRED IMPORTED_TARGET assimp)
find_package(fcl REQUIRED)            # after Eigen3 (top level)
find_package(tinyxml2 REQUIRED)

add_library(mrsim_sim STATIC
  parse.cc
  input_file.cc
  world_validate.cc
  internal/xml_safety.cc
  internal/gltf_check.cc
  world_def.cc
  world_file.cc
  world_generator.cc
  assets.cc
  model.cc
  world.cc
  episode.cc
  urdf_model.cc
  mesh.cc
  geometry.cc
  visibility_reference.cc
  diff_drive.cc
  physics.cc
  bullet_physics.cc
  kinematic_physics.cc
  point_physics.cc
  engagement.cc
  epo_scenario.cc
  uav.cc
  camera.cc
  c2.cc
  internal/bullet_world.cc
)
target_link_libraries(mrsim_sim
  PUBLIC mrsim_planners PkgConfig::MRSIM_BULLET
  PRIVATE fcl PkgConfig::MRSIM_URDFDOM PkgConfig::MRSIM_ASSIMP tinyxml2::tinyxml2 nlohmann_json::nlohmann_json)
target_compile_definitions(mrsim_sim PUBLIC BT_USE_DOUBLE_PRECISION)
set_source_files_properties(mesh.cc PROPERTIES COMPILE_DEFINITIONS MRSIM_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
mrsim_target_options(mrsim_sim)
