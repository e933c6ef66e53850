add_catch_tests(test_rib
  recording_renderer.cpp
  test_tokenizer.cpp
  test_declarations.cpp
  test_param_list.cpp
  test_parser.cpp
  test_archives.cpp
  test_fuzz.cpp
)
target_link_libraries(test_rib PRIVATE reyes_rib)
