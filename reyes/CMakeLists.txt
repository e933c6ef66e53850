# The REYES pipeline: RIB front end, primitives, dicing, grids, hider.

# The RIB front end: tokenizer, typed parameter lists, and a parser that drives an abstract
# RibRenderer. No third-party dependency.
add_library(reyes_rib STATIC
  rib/source_location.cpp
  rib/diagnostics.cpp
  rib/tokenizer.cpp
  rib/declarations.cpp
  rib/value.cpp
  rib/param_list.cpp
  rib/basis.cpp
  rib/parser.cpp
)
target_include_directories(reyes_rib PUBLIC ${PROJECT_SOURCE_DIR})

# Files written in one step (a temporary renamed into place): images, scenes, plots.
add_library(reyes_files STATIC atomic_file.cpp)
target_include_directories(reyes_files PUBLIC ${PROJECT_SOURCE_DIR})

# The renderer core. Each part appends its sources to this list.
add_library(reyes STATIC
  basis.cpp
  camera.cpp
  grid.cpp
  grid_shading.cpp
  curves.cpp
  pixel_filter.cpp
  hider.cpp
  framebuffer.cpp
  image_output.cpp
  parametric_surface.cpp
  quadrics.cpp
  polygons.cpp
  subdivision.cpp
  scene_builder.cpp
  delayed_archive.cpp
  ray_scene.cpp
  renderer.cpp
  light_builder.cpp
  scene_lighting.cpp
  hit_shading.cpp
)
target_include_directories(reyes PUBLIC ${PROJECT_SOURCE_DIR})
find_package(TBB CONFIG REQUIRED)
target_link_libraries(reyes PUBLIC reyes_rib reyes_files hair shading PRIVATE TBB::tbb)

# Binding of Surface parameter lists to the shading library's parameters. A library of its own so
# that hairbsdf and tests need only the RIB front end and hair/, not the renderer core.
add_library(reyes_shading_binding STATIC
  surface_parameters.cpp
)
target_include_directories(reyes_shading_binding PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(reyes_shading_binding PUBLIC reyes_rib hair)
target_link_libraries(reyes PUBLIC reyes_shading_binding)

# image_output.cpp writes files with OpenImageIO; its header exposes none of it.
find_package(OpenImageIO CONFIG REQUIRED)
target_link_libraries(reyes PRIVATE OpenImageIO::OpenImageIO)

# ray_scene.cpp traces shadow and indirect rays with Embree; its header exposes none of it.
find_package(embree 3 CONFIG REQUIRED)
target_link_libraries(reyes PRIVATE embree)

# subdivision.cpp evaluates limit surfaces with OpenSubdiv; its header exposes none of it.
find_package(OpenSubdiv 3.5 MODULE REQUIRED)
target_link_libraries(reyes PRIVATE OpenSubdiv::osdCPU)
