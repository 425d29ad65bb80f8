# tools/: the deterministic scene generator and its helpers.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/scenegen/CMakeLists.txt)
  add_subdirectory(scenegen)
endif()
# tools/udp-relay: the bounded delay/jitter relay of the network fault tests.
add_subdirectory(udp-relay)
