# Whole renders: analytic images, determinism, small stored-image regressions, the render
# command line and degenerate geometry. Fast tier < 60 s on two cores; anything slower is [slow].
find_package(OpenImageIO CONFIG REQUIRED)

add_catch_tests(test_render
  test_analytic.cpp
  test_determinism.cpp
  test_regression.cpp
  test_cli.cpp
  test_degenerate.cpp
)
target_link_libraries(test_render PRIVATE reyes OpenImageIO::OpenImageIO)
target_include_directories(test_render PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(test_render PRIVATE
  RENDER_PATH="$<TARGET_FILE:render>"
  HAIRGEN_PATH="$<TARGET_FILE:hairgen>"
  RENDER_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/app/examples")
add_dependencies(test_render render hairgen)
