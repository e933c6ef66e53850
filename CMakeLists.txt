cmake_minimum_required(VERSION 3.20)
project(hairreyes VERSION 0.1 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)

add_compile_options(-Wall -Wextra -Wpedantic)
include(GNUInstallDirs)

# shading/ and hair/ are the embeddable library: they use no third-party package.
add_subdirectory(shading)
add_subdirectory(hair)
add_subdirectory(reyes)
add_subdirectory(app)
include(install)

enable_testing()
add_subdirectory(tests)
