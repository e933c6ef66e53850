# The hair BSDF: Sadeghi et al. 2010 with ISHair importance sampling. Depends on shading/ only.
add_library(hair STATIC
  hair_parameters.cpp
  hair_bsdf.cpp
)
target_link_libraries(hair PUBLIC shading)
