# The shading library: maths, sampling and lighting with no third-party dependency, so that
# another renderer can embed it together with hair/.
add_library(shading INTERFACE)
target_include_directories(shading INTERFACE ${PROJECT_SOURCE_DIR})
