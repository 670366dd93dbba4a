# mrsim_sim: world files, URDF, meshes, Bullet physics, FCL geometry (DESIGN.md).
# Populated by the simulation-core work; until then an interface target that
# carries the layer rule (sim depends on planners).
add_library(mrsim_sim INTERFACE)
target_link_libraries(mrsim_sim INTERFACE mrsim_planners)
