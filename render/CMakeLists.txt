# mrsim_render: OSMesa renderer, PNG and MP4 output; reads sim through const
# references. Populated by the rendering work.
add_library(mrsim_render INTERFACE)
target_link_libraries(mrsim_render INTERFACE mrsim_sim)
