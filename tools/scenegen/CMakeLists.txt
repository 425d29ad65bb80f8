# lantern_scenegen: the deterministic default-scene generator (see README.md).
add_executable(lantern_scenegen main.cpp GltfWriter.cpp Meshes.cpp Scene.cpp SceneMaterials.cpp
  Textures.cpp)
lantern_warnings(lantern_scenegen)
# Result<T> is header-only; the generator links nothing else of ours.
target_include_directories(lantern_scenegen PRIVATE ${CMAKE_SOURCE_DIR}/runtime)
target_link_libraries(lantern_scenegen PRIVATE glm::glm nlohmann_json::nlohmann_json
  PkgConfig::STB)
# A fixed place, so tests find the binary without knowing this folder's layout.
set_target_properties(lantern_scenegen PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tools)
