# The hair BSDF: Sadeghi et al. 2010 with ISHair importance sampling. Depends on shading/ only.
add_library(hair STATIC
  hair_parameters.cpp
  hair_bsdf.cpp
)
target_link_libraries(hair PUBLIC shading)
# Position-independent for plugins, as shading/ is (see there).
set_target_properties(hair PROPERTIES POSITION_INDEPENDENT_CODE ON OUTPUT_NAME hairreyes_hair)
target_compile_options(hair PRIVATE -fno-semantic-interposition)
