# The hair BSDF test suite (hair-model.md, testing.md). Untagged tests are the fast tier; tests
# tagged [slow] run finer variants of the statistical tests. Shared helpers: hair_reference.h (the
# double-precision reference), chi_square.h (statistics), hair_test_support.h (materials, views,
# quadrature, histograms), test_tally.h (reporting many comparisons).
add_catch_tests(test_hair
  test_reference.cpp
  test_normalisation.cpp
  test_chi_square.cpp
  test_sampling.cpp
  test_estimators.cpp
  test_weights.cpp
  test_batch.cpp
  test_bad_input.cpp
  test_parameters.cpp
  test_glint.cpp
)
target_link_libraries(test_hair PRIVATE hair)
target_include_directories(test_hair PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
