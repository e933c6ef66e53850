# The README's embedding example must build against shading/ and hair/ alone and run.
add_executable(embed_hair_bsdf embed_hair_bsdf.cpp)
target_link_libraries(embed_hair_bsdf PRIVATE hair)
add_test(NAME embedding.hair_bsdf COMMAND embed_hair_bsdf)
set_tests_properties(embedding.hair_bsdf PROPERTIES LABELS fast)
