# Command-line programs, built into build/bin.

add_executable(bench_hair_sampling bench_hair_sampling.cpp)
target_link_libraries(bench_hair_sampling PRIVATE hair)

find_package(OpenImageIO CONFIG REQUIRED)

# Pieces the command-line programs share: option parsing and atomic image output.
add_library(app_common STATIC
  command_line.cpp
  image_file.cpp
)
target_include_directories(app_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(app_common PUBLIC OpenImageIO::OpenImageIO reyes_files)

# Look-development pieces of hairbsdf, a library so that tests can call them directly: the
# albedo quadrature and the lobe chart.
add_library(hair_lookdev STATIC
  hair_albedo.cpp
  canvas.cpp
  lobe_plot.cpp
)
target_include_directories(hair_lookdev PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hair_lookdev PUBLIC hair OpenImageIO::OpenImageIO)

# hairbsdf: the hair BSDF on its own (interface.md, section 1).
add_executable(hairbsdf hairbsdf.cpp)
target_link_libraries(hairbsdf PRIVATE hair_lookdev app_common reyes_shading_binding hair)

# The procedural hair generator: a library the tests use directly, and the hairgen program.
add_library(hair_generator STATIC hair_generator.cpp)
target_link_libraries(hair_generator PUBLIC shading)

add_executable(hairgen hairgen.cpp)
target_link_libraries(hairgen PRIVATE hair_generator app_common)

# render: the REYES renderer (interface.md, section 1).
add_executable(render render.cpp render_stats.cpp progress_bar.cpp)
target_link_libraries(render PRIVATE reyes app_common)

# bench_reyes: REYES scaling benchmark; runs hairgen and render (next to it in build/bin).
add_executable(bench_reyes bench_reyes.cpp)
target_link_libraries(bench_reyes PRIVATE reyes)
add_dependencies(bench_reyes render hairgen)

# bench_shadow_rays: RayScene::transmittance against plain Embree on a hairgen scalp.
find_package(embree 3 CONFIG REQUIRED)
add_executable(bench_shadow_rays bench_shadow_rays.cpp)
target_link_libraries(bench_shadow_rays PRIVATE reyes hair_generator embree)

# bench_lighting: ISHair against uniform BSDF sampling on app/examples/lighting, in process.
add_executable(bench_lighting bench_lighting.cpp)
target_link_libraries(bench_lighting PRIVATE reyes hair_lookdev app_common)
target_compile_definitions(bench_lighting
  PRIVATE HAIRREYES_LIGHTING_SCENES="${PROJECT_SOURCE_DIR}/app/examples/lighting")
