# The libFuzzer targets (tests/fuzz/README.md). Only configured by the top level with
# -DLANTERN_FUZZ=ON (tools/lantern.sh fuzz, build dir build-fuzz, clang): no Vulkan, no
# SDL, only the parsers' code. The top level has already put -fsanitize=address,
# undefined and the fuzzer's coverage instrumentation on every object of this build.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "LANTERN_FUZZ needs clang (libFuzzer); configure with CC=clang CXX=clang++")
endif()

set(LANTERN_RUNTIME_DIR ${CMAKE_SOURCE_DIR}/runtime)
# The parts of lantern_runtime the fuzzed parsers live in: the glTF loader and the JPEG
# slice coder (the slicer only for seeds), with Result. Nothing of vk/, render/, SDL.
file(GLOB LANTERN_FUZZ_SCENE_SOURCES CONFIGURE_DEPENDS ${LANTERN_RUNTIME_DIR}/scene/*.cpp)
add_library(lantern_fuzz_runtime STATIC
  ${LANTERN_FUZZ_SCENE_SOURCES}
  ${LANTERN_RUNTIME_DIR}/core/Result.cpp
  ${LANTERN_RUNTIME_DIR}/stream/JpegErrorManager.cpp
  ${LANTERN_RUNTIME_DIR}/stream/JpegSliceDecoder.cpp
  ${LANTERN_RUNTIME_DIR}/stream/JpegSlicer.cpp)
lantern_warnings(lantern_fuzz_runtime)
target_include_directories(lantern_fuzz_runtime PUBLIC ${LANTERN_RUNTIME_DIR} ${CMAKE_SOURCE_DIR})
target_compile_definitions(lantern_fuzz_runtime PUBLIC GLM_FORCE_DEPTH_ZERO_TO_ONE GLM_FORCE_RADIANS)
target_link_libraries(lantern_fuzz_runtime PUBLIC lantern_game lantern_net glm::glm
  nlohmann_json::nlohmann_json PRIVATE TinyGLTF::TinyGLTF PkgConfig::STB PkgConfig::LIBJPEG)

# One executable per target: tests/fuzz/targets/Fuzz<Name>.cpp -> lantern_fuzz_<name>,
# seeds in tests/fuzz/<name>/.
set(LANTERN_FUZZ_TARGETS wire beacon snapshot snapshot_chunks slice gltf)
set(LANTERN_FUZZ_SOURCES_wire FuzzWire.cpp)
set(LANTERN_FUZZ_SOURCES_beacon FuzzBeacon.cpp)
set(LANTERN_FUZZ_SOURCES_snapshot FuzzSnapshot.cpp)
set(LANTERN_FUZZ_SOURCES_snapshot_chunks FuzzSnapshotChunks.cpp)
set(LANTERN_FUZZ_SOURCES_slice FuzzSlice.cpp)
set(LANTERN_FUZZ_SOURCES_gltf FuzzGltf.cpp)
foreach(name IN LISTS LANTERN_FUZZ_TARGETS)
  add_executable(lantern_fuzz_${name} targets/${LANTERN_FUZZ_SOURCES_${name}})
  lantern_warnings(lantern_fuzz_${name})
  target_link_libraries(lantern_fuzz_${name} PRIVATE lantern_fuzz_runtime)
  target_link_options(lantern_fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
# The list tools/lantern.sh fuzz runs, so the script and this file cannot disagree.
file(WRITE ${CMAKE_BINARY_DIR}/fuzz-targets.txt "${LANTERN_FUZZ_TARGETS}\n")

# The seed writer: real encoders, and the tests' sample messages and glTF builders.
add_executable(lantern_fuzz_seeds targets/FuzzSeeds.cpp)
lantern_warnings(lantern_fuzz_seeds)
target_include_directories(lantern_fuzz_seeds PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(lantern_fuzz_seeds PRIVATE
  LANTERN_SAMPLES_DIR="${CMAKE_SOURCE_DIR}/../shared/gltf-samples")
target_link_libraries(lantern_fuzz_seeds PRIVATE lantern_fuzz_runtime PkgConfig::STB)
