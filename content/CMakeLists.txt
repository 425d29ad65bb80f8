# content/: the default scene is written at build time by tools/scenegen into
# build/content/default/ (deterministic: the same bytes every build).
if(TARGET lantern_scenegen)
  set(LANTERN_DEFAULT_SCENE ${CMAKE_BINARY_DIR}/content/default/scene.gltf)
  add_custom_command(OUTPUT ${LANTERN_DEFAULT_SCENE}
    COMMAND lantern_scenegen --out ${CMAKE_BINARY_DIR}/content/default
    DEPENDS lantern_scenegen
    COMMENT "scenegen: default scene")
  add_custom_target(lantern_content ALL DEPENDS ${LANTERN_DEFAULT_SCENE})
endif()
