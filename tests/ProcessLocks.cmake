# Included by CTest after doctest_discover_tests' list (TEST_INCLUDE_FILES, in order):
# tests that start `lantern` processes on loopback and assert on timing hold one
# resource lock, so `ctest -j` never runs two of them side by side on a 2-core machine.
foreach(test IN LISTS lantern_tests_TESTS)
  if(test MATCHES "^(stream faults|stream session|host hardening|play election|play session): ")
    set_tests_properties("${test}" PROPERTIES RESOURCE_LOCK lantern_processes)
  endif()
endforeach()
