# Included by CTest after doctest_discover_tests' list (TEST_INCLUDE_FILES, in order):
# tests that start `lantern` processes on loopback and assert on timing hold one
# resource lock, so `ctest -j` never runs two of them side by side on a 2-core machine.
# The network harness and fault tests (NetLab namespaces, tools/udp-relay) hold it too: they
# measure rates and delays. Where namespaces are not permitted they print LANTERN-SKIP and
# ctest reports them as Skipped, not Passed (tests/NetNamespaces.h).
foreach(test IN LISTS lantern_tests_TESTS)
  if(test MATCHES "^(stream faults|stream session|host hardening|net faults|netns lab|udp relay|play election|play session|play netns|pin session): ")
    set_tests_properties("${test}" PROPERTIES RESOURCE_LOCK lantern_processes)
  endif()
  if(test MATCHES "^(net faults|netns lab|play netns): ")
    # Alone, too: they time processes in namespaces (a host answering within 2 s, a killed
    # orphan gone), and a lavapipe test beside them on the 2 cores made both fail once.
    set_tests_properties("${test}" PROPERTIES SKIP_REGULAR_EXPRESSION "LANTERN-SKIP: "
                                              RUN_SERIAL TRUE)
  endif()
endforeach()
