# Read by ctest in each test folder after that folder's discovered GoogleTest tests
# (CMakeLists.txt adds it): a test named Suite.Slow_Name, declared TEST(Suite, Slow_Name), is
# labelled `slow` (tests/support/test_support.h gives the rule). gtest_discover_tests leaves each
# executable's test names in a variable <target>_TESTS, which is what this reads.
get_cmake_property(_headmotion_variables VARIABLES)
foreach(_headmotion_list IN LISTS _headmotion_variables)
  if(_headmotion_list MATCHES "_TESTS$")
    foreach(_headmotion_test IN LISTS ${_headmotion_list})
      if(_headmotion_test MATCHES "^[^.]+\\.Slow_")
        set_tests_properties(${_headmotion_test} PROPERTIES LABELS slow)
      endif()
    endforeach()
  endif()
endforeach()
