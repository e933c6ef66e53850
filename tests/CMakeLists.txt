find_package(Catch2 CONFIG REQUIRED)
include(Catch)

# One Catch2 executable per module; tests tagged [slow] get the ctest label "slow". The slow
# tier is discovered only in modules whose sources mention the tag (Catch2 warns about an
# executable with no tests for the spec); editing a source re-runs this check.
#
# Every ctest test runs its Catch2 test case by name, and fails if the name matches nothing
# (--warn NoTests). Before, 30 test cases passed without running: CMake's lists split a name
# at ";" and cannot cope with an unmatched "[" (which glued 27 names into one), and Catch2 reads
# a backslash in a name as an escape. Test names therefore avoid [ ] ; and \.
function(add_catch_tests name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE Catch2::Catch2WithMain)
  catch_discover_tests(${name} TEST_SPEC "~[slow]" EXTRA_ARGS --warn NoTests
                       PROPERTIES LABELS fast)
  set(has_slow_tests FALSE)
  foreach(source IN LISTS ARGN)
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${source})
    file(READ ${source} text)
    string(FIND "${text}" "[slow]" at)
    if(NOT at EQUAL -1)
      set(has_slow_tests TRUE)
    endif()
  endforeach()
  if(has_slow_tests)
    catch_discover_tests(${name} TEST_SPEC "[slow]" EXTRA_ARGS --warn NoTests
                         PROPERTIES LABELS slow TIMEOUT 1800)
  endif()
endfunction()
add_subdirectory(embedding)
add_subdirectory(rib)
add_subdirectory(hair)
add_subdirectory(shading)
add_subdirectory(lighting)
add_subdirectory(app)
add_subdirectory(reyes)
add_subdirectory(render)
