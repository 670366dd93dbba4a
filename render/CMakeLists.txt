# mrsim_render: OSMesa GL 4.5 core renderer, PNG and MP4 output; reads sim
# through const references and never changes it (docs/architecture.md).
find_package(PkgConfig REQUIRED)
pkg_check_modules(MRSIM_OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(ZLIB REQUIRED)

add_library(mrsim_render STATIC
  camera.cc
  colormap.cc
  font.cc
  gl_context.cc
  image.cc
  recorder.cc
  renderer.cc
  scene.cc
  video.cc
  world_scene.cc
  internal/canvas.cc
  internal/gl_functions.cc
  internal/label_layout.cc
  internal/mesh_builder.cc
  internal/robot_visuals.cc
)
target_link_libraries(mrsim_render
  PUBLIC mrsim_sim
  PRIVATE PkgConfig::MRSIM_OSMESA ZLIB::ZLIB)
mrsim_target_options(mrsim_render)
