# The shading library: frames, random numbers, sampling warps, angle wrapping, distributions and
# lights. The statistical tests share tests/hair/chi_square.h.
add_catch_tests(test_shading
  test_frame.cpp
  test_rng.cpp
  test_sampling.cpp
  test_vecmath.cpp
  test_distribution.cpp
  test_lights.cpp
  test_spherical_triangle.cpp
  test_low_discrepancy.cpp
)
target_link_libraries(test_shading PRIVATE shading)

# Light declarations to lights (reyes/light_builder.h), and lat-long lookups compared with
# OpenImageIO's TextureSystem: these need OpenImageIO and the renderer core.
find_package(OpenImageIO CONFIG REQUIRED)
add_catch_tests(test_light_builder test_light_builder.cpp)
target_link_libraries(test_light_builder PRIVATE reyes OpenImageIO::OpenImageIO)
