# The hairbsdf command-line tool, run as a user would run it, and the Surface binding it uses.
find_package(OpenImageIO CONFIG REQUIRED)

add_catch_tests(test_hairbsdf_cli
  test_hairbsdf_cli.cpp
  test_surface_parameters.cpp
)
target_link_libraries(test_hairbsdf_cli PRIVATE hair_lookdev reyes_shading_binding hair
                      OpenImageIO::OpenImageIO)
target_compile_definitions(test_hairbsdf_cli PRIVATE HAIRBSDF_PATH="$<TARGET_FILE:hairbsdf>")
add_dependencies(test_hairbsdf_cli hairbsdf)

# The procedural hair generator behind hairgen, tested as a library.
add_catch_tests(test_hairgen test_hairgen.cpp)
target_link_libraries(test_hairgen PRIVATE hair_generator)

# hairgen run as a user runs it: bad use exits with status 2 and writes nothing; the same seed
# writes the same bytes.
add_test(NAME app.hairgen_bad_option
         COMMAND sh -c "\"$1\" --strands 0 -o bad.rib 2>/dev/null; test $? -eq 2 && ! test -e bad.rib"
                 sh $<TARGET_FILE:hairgen>
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME app.hairgen_deterministic
         COMMAND sh -c "mkdir -p one two && \"$1\" --style scalp --strands 300 --seed 5 -o one/h.rib && \"$1\" --style scalp --strands 300 --seed 5 -o two/h.rib && cmp one/h.rib two/h.rib"
                 sh $<TARGET_FILE:hairgen>
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(app.hairgen_bad_option app.hairgen_deterministic PROPERTIES LABELS fast)
