# content/: the default arena and the game's props are written at build time by
# tools/scenegen into build/content/default/ (deterministic: the same bytes every build).
if(TARGET lantern_scenegen)
  set(LANTERN_DEFAULT_DIR ${CMAKE_BINARY_DIR}/content/default)
  add_custom_command(OUTPUT ${LANTERN_DEFAULT_DIR}/scene.gltf ${LANTERN_DEFAULT_DIR}/props.gltf
    COMMAND lantern_scenegen --out ${LANTERN_DEFAULT_DIR}
    DEPENDS lantern_scenegen
    COMMENT "scenegen: default arena and props")
  add_custom_target(lantern_content ALL
    DEPENDS ${LANTERN_DEFAULT_DIR}/scene.gltf ${LANTERN_DEFAULT_DIR}/props.gltf)
endif()
