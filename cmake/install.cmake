# `cmake --install build [--prefix DIR]` installs the commands (component "commands") and the
# embeddable library (component "library"): the headers of shading/ and hair/ under
# include/hairreyes, their static libraries and a CMake package, so that a host renderer writes
#   find_package(hairreyes 0.1 REQUIRED)
#   target_link_libraries(host PRIVATE hairreyes::hair)
# and includes "hair/hair_bsdf.h", "shading/lights.h" and so on, as the code here does.
include(CMakePackageConfigHelpers)

install(TARGETS render hairbsdf hairgen RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        COMPONENT commands)

set(HAIRREYES_PACKAGE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/hairreyes)
install(TARGETS shading hair EXPORT hairreyesTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT library)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/shading ${PROJECT_SOURCE_DIR}/hair
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hairreyes COMPONENT library
        FILES_MATCHING PATTERN "*.h")
install(EXPORT hairreyesTargets NAMESPACE hairreyes:: DESTINATION ${HAIRREYES_PACKAGE_DIR}
        COMPONENT library)
file(WRITE ${PROJECT_BINARY_DIR}/hairreyesConfig.cmake
     "include(\"\${CMAKE_CURRENT_LIST_DIR}/hairreyesTargets.cmake\")\n")
write_basic_package_version_file(${PROJECT_BINARY_DIR}/hairreyesConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/hairreyesConfig.cmake
              ${PROJECT_BINARY_DIR}/hairreyesConfigVersion.cmake
        DESTINATION ${HAIRREYES_PACKAGE_DIR} COMPONENT library)
