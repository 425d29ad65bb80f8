find_package(doctest REQUIRED)
include(${doctest_DIR}/doctest.cmake)
file(GLOB LANTERN_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(lantern_tests ${LANTERN_TEST_SOURCES})
lantern_warnings(lantern_tests)
# gcc 12 warns "may be used uninitialized" inside libstdc++'s <regex> when it is compiled
# with -fsanitize=address (GCC's manual: the sanitizers make that warning unreliable). In
# the sanitizer build it stays a warning for the whole test binary: a list of the files
# that use std::regex (directly or through a test header) broke whenever one was added.
if(LANTERN_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(lantern_tests PRIVATE -Wno-error=maybe-uninitialized)
endif()
target_link_libraries(lantern_tests PRIVATE lantern_runtime doctest::doctest)
# The Khronos samples live beside the checkout (../shared), never in the repo: a clone made
# elsewhere names them with -DLANTERN_SAMPLES_DIR, and is told at configure time if not.
set(LANTERN_SAMPLES_DIR "${CMAKE_SOURCE_DIR}/../shared/gltf-samples" CACHE PATH
    "the glTF sample models the tests load")
if(NOT EXISTS "${LANTERN_SAMPLES_DIR}")
  message(WARNING "LANTERN_SAMPLES_DIR ${LANTERN_SAMPLES_DIR}: not found; the tests that load "
                  "the glTF samples will fail naming it (set -DLANTERN_SAMPLES_DIR=...)")
endif()
target_compile_definitions(lantern_tests PRIVATE
  LANTERN_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  LANTERN_BINARY_DIR="${CMAKE_BINARY_DIR}"
  LANTERN_SAMPLES_DIR="${LANTERN_SAMPLES_DIR}")
add_dependencies(lantern_tests lantern)
doctest_discover_tests(lantern_tests
  WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
  PROPERTIES ENVIRONMENT "LANTERN_VALIDATION=1")
# Multi-process tests with timing assertions: one at a time (tests/ProcessLocks.cmake).
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES
  ${CMAKE_CURRENT_SOURCE_DIR}/ProcessLocks.cmake)
# Cases in the doctest suite `multiprocess` (real host/peer processes, timing
# assertions) run alone: RUN_SERIAL, set per case after discovery (tests/README.md).
set(LANTERN_SERIAL_TESTS_FILE ${CMAKE_CURRENT_BINARY_DIR}/lantern_tests_serial.cmake)
add_custom_command(TARGET lantern_tests POST_BUILD
  BYPRODUCTS ${LANTERN_SERIAL_TESTS_FILE}
  COMMAND ${CMAKE_COMMAND}
    -D "TEST_EXECUTABLE=$<TARGET_FILE:lantern_tests>"
    -D "SUITE=multiprocess"
    -D "OUTPUT=${LANTERN_SERIAL_TESTS_FILE}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/SerialTests.cmake
  VERBATIM)
# After doctest's include file, so the entries it names already exist.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/lantern_tests_serial_include.cmake
  "if(EXISTS \"${LANTERN_SERIAL_TESTS_FILE}\")\n  include(\"${LANTERN_SERIAL_TESTS_FILE}\")\nendif()\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES
  ${CMAKE_CURRENT_BINARY_DIR}/lantern_tests_serial_include.cmake)
# ScenegenTest runs the generator binary from ${CMAKE_BINARY_DIR}/tools.
if(TARGET lantern_scenegen)
  add_dependencies(lantern_tests lantern_scenegen)
endif()
# The network fault tests run ${CMAKE_BINARY_DIR}/udp-relay (tools/udp-relay).
if(TARGET lantern_udp_relay)
  add_dependencies(lantern_tests lantern_udp_relay)
endif()
target_link_libraries(lantern_tests PRIVATE nlohmann_json::nlohmann_json glm::glm PkgConfig::SODIUM)
