# lantern_runtime: everything host- and peer-side that is not game or net logic.
file(GLOB_RECURSE LANTERN_RUNTIME_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/scene/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/vk/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/render/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/image/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/session/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/platform/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/stream/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/telemetry/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/tier/*.cpp)
add_library(lantern_runtime STATIC ${LANTERN_RUNTIME_SOURCES})
lantern_warnings(lantern_runtime)
target_include_directories(lantern_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/shaders
  ${CMAKE_SOURCE_DIR})
# The Vulkan loader is opened at run time (dlopen), so only the headers are used.
target_compile_definitions(lantern_runtime PUBLIC VK_NO_PROTOTYPES GLM_FORCE_DEPTH_ZERO_TO_ONE
  GLM_FORCE_RADIANS)
# SDL2 is public: platform/InputRouter.h takes SDL_Event.
target_link_libraries(lantern_runtime PUBLIC lantern_game lantern_net glm::glm nlohmann_json::nlohmann_json
  SDL2::SDL2
  PRIVATE CLI11::CLI11 TinyGLTF::TinyGLTF PkgConfig::STB PkgConfig::LIBJPEG lantern_shaders ${CMAKE_DL_LIBS} Threads::Threads)
