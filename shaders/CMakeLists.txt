# GLSL → SPIR-V at build time, embedded as C arrays (build/shaders/<stage>.spv.h):
# the binary carries its shaders, and nothing compiled is ever committed.
# --depfile makes a change to an included shaders/shared/*.h rebuild its users.
file(GLOB LANTERN_SHADER_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.vert ${CMAKE_CURRENT_SOURCE_DIR}/*.frag
  ${CMAKE_CURRENT_SOURCE_DIR}/*.comp ${CMAKE_CURRENT_SOURCE_DIR}/*.rgen
  ${CMAKE_CURRENT_SOURCE_DIR}/*.rmiss ${CMAKE_CURRENT_SOURCE_DIR}/*.rahit
  ${CMAKE_CURRENT_SOURCE_DIR}/*.rchit)
set(out_dir ${CMAKE_CURRENT_BINARY_DIR}/spv)
file(MAKE_DIRECTORY ${out_dir})
set(outputs)
foreach(src ${LANTERN_SHADER_SOURCES})
  get_filename_component(name ${src} NAME)
  string(MAKE_C_IDENTIFIER ${name} ident)
  set(out ${out_dir}/${name}.h)
  add_custom_command(OUTPUT ${out}
    COMMAND ${GLSLANG} --quiet --target-env vulkan1.3 -I${CMAKE_CURRENT_SOURCE_DIR}
            --vn kSpv_${ident} --depfile ${out}.d -o ${out} ${src}
    DEPENDS ${src}
    DEPFILE ${out}.d
    COMMENT "glslang ${name}")
  list(APPEND outputs ${out})
endforeach()
# Passes built both ways (shaders/RtPath.glsl): each of these compute shaders is compiled a
# second time as a ray generation shader with LANTERN_RT_PIPELINE defined, into
# spv/<Name>.rgen.h (kSpv_<Name>_rgen), for devices with RT pipelines but no ray query.
set(LANTERN_RT_PIPELINE_PASSES RestirInitial.comp RestirSpatial.comp RestirBruteForce.comp
  Reference.comp RestirGiInitial.comp RestirGiSpatial.comp RestirGiBruteForce.comp)
foreach(name ${LANTERN_RT_PIPELINE_PASSES})
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/${name})
  string(REGEX REPLACE "\\.comp$" ".rgen" rgen ${name})
  string(MAKE_C_IDENTIFIER ${rgen} ident)
  set(out ${out_dir}/${rgen}.h)
  add_custom_command(OUTPUT ${out}
    COMMAND ${GLSLANG} --quiet --target-env vulkan1.3 -S rgen -DLANTERN_RT_PIPELINE
            -I${CMAKE_CURRENT_SOURCE_DIR} --vn kSpv_${ident} --depfile ${out}.d -o ${out} ${src}
    DEPENDS ${src}
    DEPFILE ${out}.d
    COMMENT "glslang ${name} as ${rgen}")
  list(APPEND outputs ${out})
endforeach()
add_custom_target(lantern_shaders_spv DEPENDS ${outputs})
add_library(lantern_shaders INTERFACE)
add_dependencies(lantern_shaders lantern_shaders_spv)
target_include_directories(lantern_shaders INTERFACE ${CMAKE_CURRENT_BINARY_DIR}
  ${CMAKE_CURRENT_SOURCE_DIR})
