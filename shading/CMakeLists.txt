# The shading library: maths, sampling and lighting with no third-party dependency, so that
# another renderer can embed it together with hair/.
add_library(shading STATIC
  distribution.cpp
  tabulated_bsdf.cpp
  lights.cpp
  spherical_triangle.cpp
  direct_lighting.cpp
  path_tracing.cpp
)
target_include_directories(shading PUBLIC ${PROJECT_SOURCE_DIR})
