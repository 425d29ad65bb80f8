# lantern_scenegen: the deterministic arena and props generator (see README.md).
add_executable(lantern_scenegen main.cpp Arena.cpp ArenaDressing.cpp ArenaMaterials.cpp
  Architecture.cpp GltfWriter.cpp Meshes.cpp Props.cpp Textures.cpp)
lantern_warnings(lantern_scenegen)
# Result<T> is header-only; the arena's solids come from the game's layout, so the
# geometry drawn is the geometry collided with (tools may depend on game).
target_include_directories(lantern_scenegen PRIVATE ${CMAKE_SOURCE_DIR}/runtime)
target_link_libraries(lantern_scenegen PRIVATE lantern_game glm::glm
  nlohmann_json::nlohmann_json PkgConfig::STB)
# A fixed place, so tests find the binary without knowing this folder's layout.
set_target_properties(lantern_scenegen PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tools)
