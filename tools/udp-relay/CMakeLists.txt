# udp-relay: delay and jitter for the network fault tests (see main.cpp and tools/README.md).
add_executable(lantern_udp_relay main.cpp)
lantern_warnings(lantern_udp_relay)
# Beside build/lantern, under the name people type: build/udp-relay.
set_target_properties(lantern_udp_relay PROPERTIES
  OUTPUT_NAME udp-relay
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
