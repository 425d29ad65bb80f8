# The `lantern` program: main() only wires modules.
add_executable(lantern main.cpp)
lantern_warnings(lantern)
target_link_libraries(lantern PRIVATE lantern_runtime)
set_target_properties(lantern PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
