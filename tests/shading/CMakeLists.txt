# Basics of the shading library: frames, random numbers, sampling warps, angle wrapping.
add_catch_tests(test_shading
  test_frame.cpp
  test_rng.cpp
  test_sampling.cpp
  test_vecmath.cpp
)
target_link_libraries(test_shading PRIVATE shading)
