# The README's embedding examples must build against shading/ and hair/ alone, run, and be what
# the README shows.
add_executable(readme_example_check readme_example_check.cpp)

function(add_embedding_example name heading)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE hair)
  add_test(NAME embedding.${name} COMMAND ${name})
  add_test(NAME embedding.${name}_in_readme
           COMMAND readme_example_check ${PROJECT_SOURCE_DIR}/README.md ${heading}
                   ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp)
  set_tests_properties(embedding.${name} embedding.${name}_in_readme PROPERTIES LABELS fast)
endfunction()

add_embedding_example(embed_hair_bsdf "### Embedding the BSDF")
add_embedding_example(embed_hair_lighting "### Embedding the lighting")

# The installed package serves a host that knows nothing of this tree (host/CMakeLists.txt).
add_test(NAME embedding.installed_package
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DHOST_DIR=${CMAKE_CURRENT_SOURCE_DIR}/host
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/installed_package
                 -DGENERATOR=${CMAKE_GENERATOR} -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}" "-DEXE_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/installed_package.cmake)
set_tests_properties(embedding.installed_package PROPERTIES LABELS fast)
