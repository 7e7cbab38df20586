cmake_minimum_required(VERSION 3.25)
project(shafts VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(SHAFTS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

# Every dependency is a Debian 12 package, found here; nothing is downloaded.
find_package(Vulkan REQUIRED)
find_package(glm REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(PNG REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(GTest REQUIRED)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

set(SHAFTS_WARNINGS -Wall -Wextra -Wno-missing-field-initializers)
# __FILE__ in error messages is project-relative: no machine's paths in output.
add_compile_options(-fmacro-prefix-map=${CMAKE_SOURCE_DIR}/=)
if(SHAFTS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---------------------------------------------------------------------------
# Shaders: every glsl/*.{vert,frag,comp} is compiled to SPIR-V at build time and
# embedded in the binary as a uint32_t array (glslangValidator --vn), so the
# program needs no shader files at run time. No .spv is committed.
file(GLOB SHAFTS_SHADER_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/glsl/*.vert ${CMAKE_SOURCE_DIR}/glsl/*.frag ${CMAKE_SOURCE_DIR}/glsl/*.comp)
file(GLOB SHAFTS_SHADER_INCLUDES CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/glsl/*.glsl ${CMAKE_SOURCE_DIR}/glsl/*.h)
set(SHAFTS_SHADER_OUT ${CMAKE_BINARY_DIR}/shaders)
file(MAKE_DIRECTORY ${SHAFTS_SHADER_OUT})
set(SHAFTS_SHADER_HEADERS)
set(SHAFTS_SHADER_REGISTRY_INCLUDES "")
set(SHAFTS_SHADER_REGISTRY_ENTRIES "")
foreach(src ${SHAFTS_SHADER_SOURCES})
  get_filename_component(fname ${src} NAME)           # sky.frag
  string(REPLACE "." "_" var ${fname})                 # sky_frag
  set(out ${SHAFTS_SHADER_OUT}/${fname}.h)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${GLSLANG_VALIDATOR} --quiet --target-env vulkan1.3 -I${CMAKE_SOURCE_DIR}/glsl
            --vn spv_${var} -o ${out} ${src}
    DEPENDS ${src} ${SHAFTS_SHADER_INCLUDES}
    COMMENT "glslang ${fname}" VERBATIM)
  list(APPEND SHAFTS_SHADER_HEADERS ${out})
  string(APPEND SHAFTS_SHADER_REGISTRY_INCLUDES "#include \"${fname}.h\"\n")
  string(APPEND SHAFTS_SHADER_REGISTRY_ENTRIES
         "    {\"${fname}\", spv_${var}, sizeof(spv_${var}) / sizeof(uint32_t)},\n")
endforeach()
configure_file(${CMAKE_SOURCE_DIR}/cmake/shader_registry.cpp.in
               ${SHAFTS_SHADER_OUT}/shader_registry.cpp @ONLY)
add_custom_target(shafts_shaders DEPENDS ${SHAFTS_SHADER_HEADERS})

# ---------------------------------------------------------------------------
# Libraries. engine/ is flat; the lists below say which files need a device.
function(shafts_existing out)
  set(result)
  foreach(f ${ARGN})
    if(EXISTS ${CMAKE_SOURCE_DIR}/${f})
      list(APPEND result ${CMAKE_SOURCE_DIR}/${f})
    endif()
  endforeach()
  set(${out} ${result} PARENT_SCOPE)
endfunction()

# The render graph core: plain C++ that needs only Vulkan's enum values
# (vulkan_core.h), so it is compiled, culled, ordered and barrier-planned and
# unit-tested without a device.
add_library(shafts_graph STATIC engine/graph/access.cpp engine/graph/graph.cpp engine/graph/graph_print.cpp
            engine/graph/graph_verify.cpp)
target_include_directories(shafts_graph PUBLIC ${CMAKE_SOURCE_DIR} ${Vulkan_INCLUDE_DIRS})
target_compile_options(shafts_graph PRIVATE ${SHAFTS_WARNINGS})

# CPU code that needs no device: references, numerics, image files, scenes.
shafts_existing(SHAFTS_CORE_SOURCES engine/core/atmosphere.cpp engine/core/image_io.cpp engine/scene/scene.cpp
                engine/scene/scene_limits.cpp engine/scene/heightmap.cpp engine/scene/volume.cpp engine/scene/camera.cpp engine/app/cli.cpp
                engine/app/source_tree.cpp
                engine/reference/shaft_reference.cpp engine/reference/cloud_reference.cpp)
add_library(shafts_core STATIC ${SHAFTS_CORE_SOURCES})
target_include_directories(shafts_core PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/glsl)
target_link_libraries(shafts_core PUBLIC shafts_graph glm::glm OpenEXR::OpenEXR PNG::PNG
                      TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
target_compile_options(shafts_core PRIVATE ${SHAFTS_WARNINGS})
target_compile_definitions(shafts_core PUBLIC SHAFTS_VERSION="${PROJECT_VERSION}")

# The Vulkan engine and the paper's passes (one file per paper step).
shafts_existing(SHAFTS_ENGINE_SOURCES engine/vk/vk_check.cpp engine/vk/device.cpp engine/vk/resources.cpp
                engine/vk/pipelines.cpp engine/vk/gpu_timer.cpp engine/vk/record.cpp engine/frame/frame.cpp
                engine/frame/renderer.cpp engine/app/stability.cpp)
file(GLOB SHAFTS_PASS_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/passes/*.cpp)
list(FILTER SHAFTS_PASS_SOURCES EXCLUDE REGEX "_test\\.cpp$")
add_library(shafts_engine STATIC ${SHAFTS_ENGINE_SOURCES} ${SHAFTS_PASS_SOURCES}
                                 ${SHAFTS_SHADER_OUT}/shader_registry.cpp)
add_dependencies(shafts_engine shafts_shaders)
target_include_directories(shafts_engine PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/glsl)
target_link_libraries(shafts_engine PUBLIC shafts_core Vulkan::Vulkan)
target_compile_options(shafts_engine PRIVATE ${SHAFTS_WARNINGS})

shafts_existing(SHAFTS_APP_SOURCES engine/app/main.cpp engine/bench.cpp engine/app/batch.cpp
                bench/bench.cpp)
add_custom_target(shafts_git_commit
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/git_commit.h
          -P ${CMAKE_SOURCE_DIR}/cmake/git_commit.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/git_commit.h)
# The stability table (engine/app/stability.cpp) names its commit too.
add_dependencies(shafts_engine shafts_git_commit)
target_include_directories(shafts_engine PRIVATE ${CMAKE_BINARY_DIR}/generated)
add_executable(shafts ${SHAFTS_APP_SOURCES})
add_dependencies(shafts shafts_git_commit)
target_include_directories(shafts PRIVATE ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(shafts PRIVATE shafts_engine)
target_compile_options(shafts PRIVATE ${SHAFTS_WARNINGS})

# --- viewer: `shafts view` (engine/app/viewer.cpp, README "Viewer") ---------------
# GLFW from libglfw3-dev (its CMake package) and Dear ImGui from libimgui-dev
# (pkg-config `imgui`, which also pulls in stb): Debian compiles the GLFW and
# Vulkan backends into libimgui.a and ships their headers in imgui/backends/.
# Shader hot reload (engine/vk/hot_reload.cpp) needs neither and is in the engine.
option(SHAFTS_VIEWER "Build `shafts view` (needs libglfw3-dev and libimgui-dev)" ON)
target_sources(shafts_engine PRIVATE ${CMAKE_SOURCE_DIR}/engine/vk/hot_reload.cpp)
if(SHAFTS_VIEWER)
  find_package(glfw3 3.3 REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(SHAFTS_IMGUI REQUIRED IMPORTED_TARGET imgui)
  target_sources(shafts PRIVATE ${CMAKE_SOURCE_DIR}/engine/app/viewer.cpp
                                ${CMAKE_SOURCE_DIR}/engine/vk/swapchain.cpp)
  target_link_libraries(shafts PRIVATE glfw PkgConfig::SHAFTS_IMGUI)
  target_compile_definitions(shafts PRIVATE SHAFTS_HAVE_VIEWER=1)
endif()
# --- end viewer ----------------------------------------------------------------

# ---------------------------------------------------------------------------
# Tests. Unit tests live beside the code they test (foo_test.cpp next to foo.cpp);
# GPU and command-line tests live in tests/. Every GPU test runs with the
# validation layer and synchronization validation on (SHAFTS_VALIDATE=1) and any
# message fails it.
enable_testing()
include(GoogleTest)

# CPU tests: engine/*_test.cpp whose code under test needs no device.
file(GLOB SHAFTS_CPU_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/engine/*/*_test.cpp)
list(FILTER SHAFTS_CPU_TESTS EXCLUDE REGEX "_gpu_test\\.cpp$")
add_executable(shafts_cpu_tests ${SHAFTS_CPU_TESTS})
target_link_libraries(shafts_cpu_tests PRIVATE shafts_core GTest::gtest_main)
target_compile_options(shafts_cpu_tests PRIVATE ${SHAFTS_WARNINGS})
target_compile_definitions(shafts_cpu_tests PRIVATE SHAFTS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(shafts_cpu_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cpu)

# GPU and command-line tests: tests/*_test.cpp, engine/*_gpu_test.cpp, passes/*_test.cpp.
file(GLOB SHAFTS_GPU_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*_test.cpp
     ${CMAKE_SOURCE_DIR}/engine/*/*_gpu_test.cpp ${CMAKE_SOURCE_DIR}/passes/*_test.cpp)
if(SHAFTS_GPU_TESTS)
  add_executable(shafts_gpu_tests ${SHAFTS_GPU_TESTS})
  target_link_libraries(shafts_gpu_tests PRIVATE shafts_engine GTest::gtest_main)
  target_compile_options(shafts_gpu_tests PRIVATE ${SHAFTS_WARNINGS})
  target_compile_definitions(shafts_gpu_tests PRIVATE SHAFTS_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                             SHAFTS_BINARY="$<TARGET_FILE:shafts>")
  add_dependencies(shafts_gpu_tests shafts)
  gtest_discover_tests(shafts_gpu_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS gpu ENVIRONMENT "SHAFTS_VALIDATE=1")
endif()

# The sample-scene generator (scenes/generate.cpp): writes scenes/*.gltf and their data.
add_executable(shafts_scenegen scenes/generate.cpp)
target_link_libraries(shafts_scenegen PRIVATE shafts_core)
target_compile_options(shafts_scenegen PRIVATE ${SHAFTS_WARNINGS})
# The regeneration test runs the generator and compares with the committed scenes.
add_dependencies(shafts_cpu_tests shafts_scenegen)
target_compile_definitions(shafts_cpu_tests PRIVATE SHAFTS_SCENEGEN="$<TARGET_FILE:shafts_scenegen>")
# The bad-scene tests (SceneBadInput.*) also run each file through `shafts render`
# (issue 3 §5: message and exit code as a user meets them; the binary needs no device
# for that). Not in the sanitizer build, which builds only the CPU tests and the
# generator (.ci/run): there they check the loader alone.
if(NOT SHAFTS_SANITIZE)
  add_dependencies(shafts_cpu_tests shafts)
  target_compile_definitions(shafts_cpu_tests PRIVATE SHAFTS_BINARY="$<TARGET_FILE:shafts>")
endif()

# ---------------------------------------------------------------------------
# Fuzzing (clang only): tests/fuzz_scene_loader.cpp is a libFuzzer target for
# the scene loader. The loader's library is built with coverage, ASan and
# UBSan so that the fuzzer sees inside it; the target compiles tinygltf from
# its header (Debian's libtinygltf.so is not instrumented). Its seed corpus,
# made from the sample scenes at build time, lands in <build>/fuzz_seeds.
#   cmake -S . -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DSHAFTS_FUZZ=ON
#   cmake --build build-fuzz --target shafts_fuzz_seeds
#   build-fuzz/shafts_fuzz_scene_loader -dict=tests/fuzz_scene_loader.dict CORPUS build-fuzz/fuzz_seeds
option(SHAFTS_FUZZ "Build the scene loader's libFuzzer target (needs clang)" OFF)
if(SHAFTS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SHAFTS_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(SHAFTS_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=undefined
                             -fno-omit-frame-pointer)
  foreach(lib shafts_graph shafts_core)
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link ${SHAFTS_FUZZ_SANITIZERS})
  endforeach()
  find_path(SHAFTS_STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)
  find_library(SHAFTS_STB_LIBRARY stb REQUIRED)
  add_executable(shafts_fuzz_scene_loader tests/fuzz_scene_loader.cpp)
  target_include_directories(shafts_fuzz_scene_loader SYSTEM PRIVATE ${SHAFTS_STB_INCLUDE_DIR})
  target_compile_options(shafts_fuzz_scene_loader PRIVATE ${SHAFTS_WARNINGS} -fsanitize=fuzzer
                         ${SHAFTS_FUZZ_SANITIZERS})
  target_link_options(shafts_fuzz_scene_loader PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(shafts_fuzz_scene_loader PRIVATE shafts_core ${SHAFTS_STB_LIBRARY})

  file(GLOB SHAFTS_SAMPLE_SCENES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/scenes/*.gltf
       ${CMAKE_SOURCE_DIR}/scenes/*.bin ${CMAKE_SOURCE_DIR}/scenes/*.raw)
  set(SHAFTS_FUZZ_SEEDS ${CMAKE_BINARY_DIR}/fuzz_seeds)
  add_custom_command(
    OUTPUT ${SHAFTS_FUZZ_SEEDS}.stamp
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${SHAFTS_FUZZ_SEEDS}
    COMMAND shafts_fuzz_scene_loader --make-seeds ${CMAKE_SOURCE_DIR}/scenes ${SHAFTS_FUZZ_SEEDS}
    COMMAND ${CMAKE_COMMAND} -E touch ${SHAFTS_FUZZ_SEEDS}.stamp
    DEPENDS shafts_fuzz_scene_loader ${SHAFTS_SAMPLE_SCENES}
    COMMENT "fuzz seeds from the sample scenes" VERBATIM)
  add_custom_target(shafts_fuzz_seeds ALL DEPENDS ${SHAFTS_FUZZ_SEEDS}.stamp)
endif()
