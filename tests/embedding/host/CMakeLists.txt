# A host renderer's build that knows this project only as an installed package: the embedding
# examples, and every installed header compiled on its own into a shared library that calls the
# BSDF and the lighting (hosts are often plugins: the static libraries must link into one).
cmake_minimum_required(VERSION 3.20)
project(hairreyes_host LANGUAGES CXX)

find_package(hairreyes 0.1 REQUIRED CONFIG)

foreach(example embed_hair_bsdf embed_hair_lighting)
  add_executable(${example} ${CMAKE_CURRENT_SOURCE_DIR}/../${example}.cpp)
  target_link_libraries(${example} PRIVATE hairreyes::hair)
endforeach()

get_target_property(include_dirs hairreyes::shading INTERFACE_INCLUDE_DIRECTORIES)
file(GLOB_RECURSE headers RELATIVE ${include_dirs} ${include_dirs}/*.h)
set(header_sources)
foreach(header ${headers})
  string(MAKE_C_IDENTIFIER ${header} name)
  set(source ${CMAKE_CURRENT_BINARY_DIR}/headers/${name}.cpp)
  file(WRITE ${source} "#include \"${header}\"\n")
  list(APPEND header_sources ${source})
endforeach()
add_library(host_plugin SHARED plugin.cpp ${header_sources})
target_link_libraries(host_plugin PRIVATE hairreyes::hair)
target_link_options(host_plugin PRIVATE -Wl,--no-undefined)
