cmake_minimum_required(VERSION 3.25)
project(Lantern LANGUAGES C CXX VERSION 0.1.0)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

# Validation layers are on in debug and test builds; LANTERN_VALIDATION=1 at run
# time (set by ctest) or --validation turns them on in any build.
option(LANTERN_WARNINGS_AS_ERRORS "Treat warnings in our own code as errors" ON)

# Our own code: strict warnings. Third-party headers come in as SYSTEM.
function(lantern_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
    -Wno-missing-field-initializers)
  if(LANTERN_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

find_package(Threads REQUIRED)
find_package(glm REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
# libjpeg API (not TurboJPEG's): slices are abbreviated streams, which need
# jpeg_write_tables / jpeg_suppress_tables. Debian: libjpeg62-turbo-dev.
pkg_check_modules(LIBJPEG REQUIRED IMPORTED_TARGET libjpeg)
# Debian's libenet-dev (ENet 1.3.x): the transport of lantern_net (net/Transport.h).
pkg_check_modules(ENET REQUIRED IMPORTED_TARGET libenet)
# Debian's libsodium-dev: the PIN's key exchange (ristretto255) and AEAD of lantern_net.
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)

# A libFuzzer build (tools/lantern.sh fuzz: clang, its own build dir): game/, net/ and
# the fuzz targets of tests/fuzz, everything under ASan + UBSan with the fuzzer's
# coverage; none of the program, no Vulkan, no SDL (tests/fuzz/README.md).
option(LANTERN_FUZZ "Build only the libFuzzer targets of tests/fuzz (needs clang)" OFF)
if(LANTERN_FUZZ)
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=all
    -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  add_subdirectory(game)
  add_subdirectory(net)
  add_subdirectory(tests/fuzz)
  return()
endif()

# The sanitizer build (tools/lantern.sh sanitize, build dir build-asan): the whole tree
# under ASan + UBSan, every finding fatal (tests/README.md, "Sanitizers").
option(LANTERN_SANITIZE "Build with -fsanitize=address,undefined" OFF)
if(LANTERN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
    -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Debian's libcli11-dev (header-only, with a CMake config): subcommands' command lines
# (runtime/app/Args).
find_package(CLI11 CONFIG REQUIRED)
# Debian's libsdl2-dev ships the CMake config that defines the imported target SDL2::SDL2.
find_package(SDL2 REQUIRED)
find_program(GLSLANG glslangValidator REQUIRED)

enable_testing()

add_subdirectory(shaders)
add_subdirectory(game)
add_subdirectory(net)
add_subdirectory(runtime)
add_subdirectory(runtime/cli)
add_subdirectory(tools)
add_subdirectory(content)
add_subdirectory(tests)
