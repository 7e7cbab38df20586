# Shaders: each is compiled to SPIR-V at build time and embedded in a binary
# as a uint32_t array (glslangValidator --vn), so the program needs no shader
# files at run time. No .spv is committed.
#
# A shader is a name (what C++ asks for: create_compute_pipeline, Graphics-
# PipelineDesc, engine/vk/pipelines.h), the glsl/ stage file it is compiled
# from and the defines it is compiled with. Every glsl/*.{vert,frag,comp} is
# one shader of its own name with no defines, unless cmake/shader_variants.cmake
# declares variants of it: then it is compiled once per variant and never on
# its own. The registry of each binary holds every shader's name, source and
# defines, which the viewer's hot reload (engine/vk/hot_reload.h) compiles
# with again. test_* shaders go into a registry of their own that only the
# test executables link (SHAFTS_TEST_SHADER_REGISTRY): the program ships
# without them.
#
# Sets SHAFTS_SHADER_REGISTRY and SHAFTS_TEST_SHADER_REGISTRY (the generated
# sources) and the target shafts_shaders that builds every shader.

set(SHAFTS_SHADER_VARIANTS)  # name|source|defines (defines joined by spaces)
# shafts_shader_variant(NAME SOURCE DEFINE=VALUE...): NAME is glsl/SOURCE
# compiled with -DDEFINE=VALUE for each.
function(shafts_shader_variant name source)
  if(NOT EXISTS ${CMAKE_SOURCE_DIR}/glsl/${source})
    message(FATAL_ERROR "shader variant ${name}: no glsl/${source}")
  endif()
  string(JOIN " " defines ${ARGN})
  set(SHAFTS_SHADER_VARIANTS ${SHAFTS_SHADER_VARIANTS} "${name}|${source}|${defines}" PARENT_SCOPE)
endfunction()
include(${CMAKE_SOURCE_DIR}/cmake/shader_variants.cmake)

file(GLOB SHAFTS_SHADER_SOURCES CONFIGURE_DEPENDS RELATIVE ${CMAKE_SOURCE_DIR}/glsl
     ${CMAKE_SOURCE_DIR}/glsl/*.vert ${CMAKE_SOURCE_DIR}/glsl/*.frag ${CMAKE_SOURCE_DIR}/glsl/*.comp)
file(GLOB SHAFTS_SHADER_INCLUDES CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/glsl/*.glsl ${CMAKE_SOURCE_DIR}/glsl/*.h)
set(variant_sources)
foreach(v ${SHAFTS_SHADER_VARIANTS})
  string(REPLACE "|" ";" parts "${v}")
  list(GET parts 1 source)
  list(APPEND variant_sources ${source})
endforeach()
set(shaders ${SHAFTS_SHADER_VARIANTS})
foreach(source ${SHAFTS_SHADER_SOURCES})
  if(NOT source IN_LIST variant_sources)
    list(APPEND shaders "${source}|${source}|")
  endif()
endforeach()

list(SORT shaders)  # by name: the registry's order, and hot reload's

set(SHAFTS_SHADER_OUT ${CMAKE_BINARY_DIR}/shaders)
file(MAKE_DIRECTORY ${SHAFTS_SHADER_OUT})
set(headers)
set(program_includes "")
set(program_entries "")
set(test_includes "")
set(test_entries "")
foreach(shader ${shaders})
  string(REPLACE "|" ";" parts "${shader}")
  list(GET parts 0 name)    # terrain_clouds.frag
  list(GET parts 1 source)  # terrain.frag
  list(LENGTH parts n)
  set(defines "")
  if(n GREATER 2)
    list(GET parts 2 defines)  # SHAFTS_TERRAIN_CLOUDS=1
  endif()
  string(REPLACE "." "_" var ${name})
  set(flags)
  if(NOT defines STREQUAL "")
    string(REPLACE " " ";" define_list "${defines}")
    list(TRANSFORM define_list PREPEND -D OUTPUT_VARIABLE flags)
  endif()
  set(out ${SHAFTS_SHADER_OUT}/${name}.h)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${GLSLANG_VALIDATOR} --quiet --target-env vulkan1.3 -I${CMAKE_SOURCE_DIR}/glsl
            ${flags} --vn spv_${var} -o ${out} ${CMAKE_SOURCE_DIR}/glsl/${source}
    DEPENDS ${CMAKE_SOURCE_DIR}/glsl/${source} ${SHAFTS_SHADER_INCLUDES}
    COMMENT "glslang ${name}" VERBATIM)
  list(APPEND headers ${out})
  set(entry "    {\"${name}\", \"${source}\", \"${defines}\", spv_${var},\n")
  string(APPEND entry "     sizeof(spv_${var}) / sizeof(uint32_t)},\n")
  if(name MATCHES "^test_")
    string(APPEND test_includes "#include \"${name}.h\"\n")
    string(APPEND test_entries "${entry}")
  else()
    string(APPEND program_includes "#include \"${name}.h\"\n")
    string(APPEND program_entries "${entry}")
  endif()
endforeach()

# The program's registry: kProgramShaders, which engine/vk/pipelines.cpp reads.
set(SHAFTS_SHADER_REGISTRY_WHAT "every shader of the program")
set(SHAFTS_SHADER_REGISTRY_INCLUDES "${program_includes}")
set(SHAFTS_SHADER_REGISTRY_ENTRIES "${program_entries}")
set(SHAFTS_SHADER_REGISTRY_TAIL
    "extern const std::span<const EmbeddedShader> kProgramShaders;\nconst std::span<const EmbeddedShader> kProgramShaders = kShaders;")
set(SHAFTS_SHADER_REGISTRY ${SHAFTS_SHADER_OUT}/shader_registry.cpp)
configure_file(${CMAKE_SOURCE_DIR}/cmake/shader_registry.cpp.in ${SHAFTS_SHADER_REGISTRY} @ONLY)
# The test executables' registry: added to the program's when it is loaded.
set(SHAFTS_SHADER_REGISTRY_WHAT "the test_* shaders, for the test executables")
set(SHAFTS_SHADER_REGISTRY_INCLUDES "${test_includes}")
set(SHAFTS_SHADER_REGISTRY_ENTRIES "${test_entries}")
set(SHAFTS_SHADER_REGISTRY_TAIL "[[maybe_unused]] const bool kAdded = (add_embedded_shaders(kShaders), true);")
set(SHAFTS_TEST_SHADER_REGISTRY ${SHAFTS_SHADER_OUT}/test_shader_registry.cpp)
configure_file(${CMAKE_SOURCE_DIR}/cmake/shader_registry.cpp.in ${SHAFTS_TEST_SHADER_REGISTRY}
               @ONLY)
add_custom_target(shafts_shaders DEPENDS ${headers})
