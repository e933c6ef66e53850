# The renderer core: primitives, dicing and grids. One executable per part.
add_catch_tests(test_curves test_curves.cpp)
target_link_libraries(test_curves PRIVATE reyes)
add_catch_tests(test_surfaces test_surfaces.cpp)
target_link_libraries(test_surfaces PRIVATE reyes)

# The hider and pixel filters; image output through OpenImageIO, and image_compare.h (the idiff
# regression helper other image tests include).
add_catch_tests(test_hider test_pixel_filter.cpp test_hider.cpp)
target_link_libraries(test_hider PRIVATE reyes)
find_package(OpenImageIO CONFIG REQUIRED)
add_catch_tests(test_image_output test_image_output.cpp)
target_link_libraries(test_image_output PRIVATE reyes OpenImageIO::OpenImageIO)

# The SceneBuilder: RIB requests to a Scene, and the example scenes loading cleanly.
add_catch_tests(test_scene_builder test_scene_builder.cpp)
target_link_libraries(test_scene_builder PRIVATE reyes)
target_compile_definitions(test_scene_builder PRIVATE
  EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/app/examples")

# The Embree ray-traced scene: shadow rays through hair and surfaces, closest hits.
add_catch_tests(test_ray_scene test_ray_scene.cpp)
target_link_libraries(test_ray_scene PRIVATE reyes)
