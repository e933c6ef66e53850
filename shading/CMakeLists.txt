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
# Installed headers keep their folder (shading/x.h) under include/hairreyes. Position-independent,
# so that a host can link the library into a plugin (a shared object); without semantic
# interposition, which would stop the compiler inlining the library's calls to itself.
target_include_directories(shading PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/hairreyes>)
target_compile_features(shading PUBLIC cxx_std_20)
set_target_properties(shading PROPERTIES POSITION_INDEPENDENT_CODE ON OUTPUT_NAME hairreyes_shading)
target_compile_options(shading PRIVATE -fno-semantic-interposition)
