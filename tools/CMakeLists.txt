# tools/: the deterministic scene generator and its helpers.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/scenegen/CMakeLists.txt)
  add_subdirectory(scenegen)
endif()
