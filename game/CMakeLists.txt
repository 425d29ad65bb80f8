# lantern_game: the simulation, players, cameras and rules. Depends on nothing of ours
# and on no platform library: no Vulkan, no SDL, no sockets (DESIGN §2).
file(GLOB LANTERN_GAME_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(lantern_game STATIC ${LANTERN_GAME_SOURCES})
lantern_warnings(lantern_game)
target_include_directories(lantern_game PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(lantern_game PUBLIC glm::glm)
