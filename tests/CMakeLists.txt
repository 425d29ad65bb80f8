find_package(doctest REQUIRED)
include(${doctest_DIR}/doctest.cmake)
file(GLOB LANTERN_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(lantern_tests ${LANTERN_TEST_SOURCES})
lantern_warnings(lantern_tests)
target_link_libraries(lantern_tests PRIVATE lantern_runtime doctest::doctest)
target_compile_definitions(lantern_tests PRIVATE
  LANTERN_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  LANTERN_BINARY_DIR="${CMAKE_BINARY_DIR}"
  LANTERN_SAMPLES_DIR="${CMAKE_SOURCE_DIR}/../shared/gltf-samples")
add_dependencies(lantern_tests lantern)
doctest_discover_tests(lantern_tests
  WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
  PROPERTIES ENVIRONMENT "LANTERN_VALIDATION=1")
# Multi-process tests with timing assertions: one at a time (tests/ProcessLocks.cmake).
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES
  ${CMAKE_CURRENT_SOURCE_DIR}/ProcessLocks.cmake)
# ScenegenTest runs the generator binary from ${CMAKE_BINARY_DIR}/tools.
if(TARGET lantern_scenegen)
  add_dependencies(lantern_tests lantern_scenegen)
endif()
# The network fault tests run ${CMAKE_BINARY_DIR}/udp-relay (tools/udp-relay).
if(TARGET lantern_udp_relay)
  add_dependencies(lantern_tests lantern_udp_relay)
endif()
target_link_libraries(lantern_tests PRIVATE nlohmann_json::nlohmann_json glm::glm)
