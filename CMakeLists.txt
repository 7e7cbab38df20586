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
# OpenEXR (and Imath) through their pkg-config files rather than
# find_package(OpenEXR): Debian 12's libimath-dev CMake package also declares
# Imath::PyImath_Python3_11, whose library is in python3-imath (Python
# bindings, ~30 MB with numpy and Boost.Python, that shafts does not use), so
# every configure printed that the file is missing. OpenEXR.pc and Imath.pc
# (the same packages) name the same headers and libraries, and print nothing.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SHAFTS_OPENEXR REQUIRED IMPORTED_TARGET OpenEXR)
find_package(PNG REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(GTest REQUIRED)
# libcrypto (libssl-dev): SHA-256 of batch's input files, through its EVP interface.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

set(SHAFTS_WARNINGS -Wall -Wextra -Wno-missing-field-initializers)
# __FILE__ in error messages is project-relative: no machine's paths in output.
add_compile_options(-fmacro-prefix-map=${CMAKE_SOURCE_DIR}/=)
if(SHAFTS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---------------------------------------------------------------------------
# Layers. Each folder of engine/ (and passes/, bench/) is one library that links
# only the layers below it, bottom to top:
#   engine/graph      shafts_graph      the render graph core (Vulkan's enums only)
#   engine/core       shafts_core       numerics, the atmosphere (eq. 1-6), image files
#   engine/scene      shafts_scene      scenes, camera, heightmap, volumes, the frame's settings
#   engine/reference  shafts_reference  the double-precision CPU references (tests)
#   engine/vk         shafts_vk         device, resources, pipelines, recording, swapchain
#   passes            shafts_passes     one paper step per file
#   engine/frame      shafts_frame      which passes a frame has; the renderer
#   engine/app, bench shafts_app        the front ends (command line, batch, viewer, bench)
# A library sees only its own headers and those of the layers it links: each
# compiles against an include view (a folder in the build tree that links just
# those source folders), so an #include of a higher layer fails to build. Its
# sources are its folder's *.cpp; *_test.cpp beside them are its unit tests.
function(shafts_include_view target)
  set(view ${CMAKE_BINARY_DIR}/include_views/${target})
  file(REMOVE_RECURSE ${view})
  foreach(dir ${ARGN})
    get_filename_component(parent ${view}/${dir} DIRECTORY)
    file(MAKE_DIRECTORY ${parent})
    file(CREATE_LINK ${CMAKE_SOURCE_DIR}/${dir} ${view}/${dir} SYMBOLIC)
  endforeach()
  target_include_directories(${target} PRIVATE ${view})
  # __FILE__ of a header seen through the view is project-relative too.
  target_compile_options(${target} PRIVATE -fmacro-prefix-map=${view}/=)
endfunction()

# The source folders a target may include: its own, then its layers' (transitively).
function(shafts_view_dirs out)
  set(dirs)
  foreach(item ${ARGN})
    if(TARGET ${item})
      get_property(d TARGET ${item} PROPERTY SHAFTS_VIEW_DIRS)
      list(APPEND dirs ${d})
    else()
      list(APPEND dirs ${item})
    endif()
  endforeach()
  list(REMOVE_DUPLICATES dirs)
  set(${out} ${dirs} PARENT_SCOPE)
endfunction()

# shafts_library(NAME FOLDER [DIRS extra folders it includes] [LAYERS libraries
# below it] [LINK other libraries] [SOURCES extra sources] [EXCLUDE file names])
function(shafts_library name folder)
  cmake_parse_arguments(L "" "" "DIRS;LAYERS;LINK;SOURCES;EXCLUDE" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${folder}/*.cpp)
  list(FILTER sources EXCLUDE REGEX "_test\\.cpp$")
  foreach(e ${L_EXCLUDE})
    list(REMOVE_ITEM sources ${CMAKE_SOURCE_DIR}/${folder}/${e})
  endforeach()
  add_library(${name} STATIC ${sources} ${L_SOURCES})
  shafts_view_dirs(dirs ${folder} ${L_DIRS} ${L_LAYERS})
  set_property(TARGET ${name} PROPERTY SHAFTS_VIEW_DIRS ${dirs})
  shafts_include_view(${name} ${dirs})
  target_link_libraries(${name} PUBLIC ${L_LAYERS} ${L_LINK})
  target_compile_options(${name} PRIVATE ${SHAFTS_WARNINGS})
endfunction()

# ---------------------------------------------------------------------------
# Shaders (cmake/shaders.cmake; their variants in cmake/shader_variants.cmake).
include(${CMAKE_SOURCE_DIR}/cmake/shaders.cmake)

# The commit the build is of, for bench results, render records and the stability table.
add_custom_target(shafts_git_commit
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/git_commit.h
          -P ${CMAKE_SOURCE_DIR}/cmake/git_commit.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/git_commit.h)

# ---------------------------------------------------------------------------
# The CPU layers: no device and no Vulkan loader (the graph needs only the
# enum values of vulkan_core.h), so they are unit-tested without one.
shafts_library(shafts_graph engine/graph LINK Vulkan::Headers)
# Every VkFormat's name, from the Vulkan headers themselves (format_name, parse_format).
find_file(SHAFTS_VULKAN_CORE_H vulkan/vulkan_core.h PATHS ${Vulkan_INCLUDE_DIRS} REQUIRED NO_DEFAULT_PATH)
set(VULKAN_CORE_H ${SHAFTS_VULKAN_CORE_H})
set(VULKAN_CORE_H_NAME vulkan/vulkan_core.h)
set(OUT ${CMAKE_BINARY_DIR}/generated/graph/vk_format_names.inc)
include(${CMAKE_SOURCE_DIR}/cmake/vk_format_names.cmake)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${SHAFTS_VULKAN_CORE_H})
target_include_directories(shafts_graph PRIVATE ${CMAKE_BINARY_DIR}/generated/graph)
shafts_library(shafts_core engine/core DIRS glsl
               LINK glm::glm PkgConfig::SHAFTS_OPENEXR PNG::PNG)
shafts_library(shafts_scene engine/scene LAYERS shafts_core
               LINK TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
shafts_library(shafts_reference engine/reference LAYERS shafts_scene)

# The Vulkan layer. The swapchain and shader hot reload need no window system
# library (the viewer brings GLFW), so they are always built.
shafts_library(shafts_vk engine/vk LAYERS shafts_graph shafts_core LINK Vulkan::Vulkan
               SOURCES ${SHAFTS_SHADER_REGISTRY})
add_dependencies(shafts_vk shafts_shaders)

# The paper's steps, then the frame made of them.
shafts_library(shafts_passes passes LAYERS shafts_vk shafts_scene)
shafts_library(shafts_frame engine/frame LAYERS shafts_passes)

# --- the front ends ------------------------------------------------------------
# `shafts view` (engine/app/viewer.cpp, README "Viewer"): GLFW from libglfw3-dev
# (its CMake package) and Dear ImGui from libimgui-dev (pkg-config `imgui`,
# which also pulls in stb): Debian compiles the GLFW and Vulkan backends into
# libimgui.a and ships their headers in imgui/backends/.
option(SHAFTS_VIEWER "Build `shafts view` (needs libglfw3-dev and libimgui-dev)" ON)
set(SHAFTS_APP_LINK OpenSSL::Crypto)  # engine/app/sha256.cpp
set(SHAFTS_APP_EXCLUDE)
if(SHAFTS_VIEWER)
  find_package(glfw3 3.3 REQUIRED)
  pkg_check_modules(SHAFTS_IMGUI REQUIRED IMPORTED_TARGET imgui)
  list(APPEND SHAFTS_APP_LINK glfw PkgConfig::SHAFTS_IMGUI)
else()
  list(APPEND SHAFTS_APP_EXCLUDE viewer.cpp viewer_camera.cpp viewer_panel.cpp viewer_present.cpp
       viewer_reload.cpp viewer_report.cpp viewer_script.cpp)
endif()
file(GLOB SHAFTS_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.cpp)
shafts_library(shafts_app engine/app DIRS bench LAYERS shafts_frame LINK ${SHAFTS_APP_LINK}
               SOURCES ${SHAFTS_BENCH_SOURCES} EXCLUDE ${SHAFTS_APP_EXCLUDE})
add_dependencies(shafts_app shafts_git_commit)
target_include_directories(shafts_app PRIVATE ${CMAKE_BINARY_DIR}/generated)
target_compile_definitions(shafts_app PUBLIC SHAFTS_VERSION="${PROJECT_VERSION}")
# Where an installed shafts finds its data (engine/app/source_tree.h): the
# install's data folder relative to its bin/ folder, "../share/shafts" under
# the GNU layout. Relative, so the prefix can be chosen at install time
# (cmake --install build --prefix P); no machine's path is compiled in.
include(GNUInstallDirs)
set(SHAFTS_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/shafts)
file(RELATIVE_PATH SHAFTS_DATA_FROM_BIN ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_PREFIX}/${SHAFTS_INSTALL_DATADIR})
target_compile_definitions(shafts_app PRIVATE SHAFTS_DATA_FROM_BIN="${SHAFTS_DATA_FROM_BIN}")
# A build finds the source tree it was configured from, wherever the build
# directory is: this file, next to the executables, holds the source tree's
# path relative to the build directory (real paths, so that it resolves from
# the executable's own path, /proc/self/exe). Not installed.
file(REAL_PATH ${CMAKE_SOURCE_DIR} SHAFTS_REAL_SOURCE_DIR)
file(REAL_PATH ${CMAKE_BINARY_DIR} SHAFTS_REAL_BINARY_DIR)
file(RELATIVE_PATH SHAFTS_SOURCE_FROM_BUILD ${SHAFTS_REAL_BINARY_DIR} ${SHAFTS_REAL_SOURCE_DIR})
if(SHAFTS_SOURCE_FROM_BUILD STREQUAL "")
  set(SHAFTS_SOURCE_FROM_BUILD .)
endif()
file(CONFIGURE OUTPUT ${CMAKE_BINARY_DIR}/shafts-source-tree CONTENT "${SHAFTS_SOURCE_FROM_BUILD}\n")
if(SHAFTS_VIEWER)
  target_compile_definitions(shafts_app PUBLIC SHAFTS_HAVE_VIEWER=1)
endif()

# The program: engine/main.cpp, the top floor, dispatches to every front end
# (the app layer's and the bench's).
add_executable(shafts ${CMAKE_SOURCE_DIR}/engine/main.cpp)
get_property(SHAFTS_APP_DIRS TARGET shafts_app PROPERTY SHAFTS_VIEW_DIRS)
shafts_include_view(shafts ${SHAFTS_APP_DIRS})
target_link_libraries(shafts PRIVATE shafts_app)
target_compile_options(shafts PRIVATE ${SHAFTS_WARNINGS})

# ---------------------------------------------------------------------------
# Install (GNU layout): bin/shafts and, under share/shafts/, what it reads at
# run time: the sample scenes with their data (the default scene, the bench's
# scenes, the sweep manifest), bench/plot.py (the bench's plot),
# engine/app/contact_sheet.py (the batch summary's contact sheet), the stability
# suite's cases (engine/app/stability_cases.json) and, with the
# viewer, glsl/ (the sources its shader hot reload rebuilds). The installed
# binary finds them relative to itself (engine/app/source_tree.h).
#   cmake --install build --prefix P   ->   P/bin/shafts, P/share/shafts/...
install(TARGETS shafts RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
file(GLOB SHAFTS_INSTALL_SCENES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/scenes/*.gltf
     ${CMAKE_SOURCE_DIR}/scenes/*.bin ${CMAKE_SOURCE_DIR}/scenes/*.raw
     ${CMAKE_SOURCE_DIR}/scenes/*.json ${CMAKE_SOURCE_DIR}/scenes/README.md)
install(FILES ${SHAFTS_INSTALL_SCENES} DESTINATION ${SHAFTS_INSTALL_DATADIR}/scenes)
install(PROGRAMS ${CMAKE_SOURCE_DIR}/bench/plot.py DESTINATION ${SHAFTS_INSTALL_DATADIR}/bench)
install(PROGRAMS ${CMAKE_SOURCE_DIR}/engine/app/contact_sheet.py
        DESTINATION ${SHAFTS_INSTALL_DATADIR}/engine/app)
install(FILES ${CMAKE_SOURCE_DIR}/engine/app/stability_cases.json
        DESTINATION ${SHAFTS_INSTALL_DATADIR}/engine/app)
if(SHAFTS_VIEWER)
  install(DIRECTORY ${CMAKE_SOURCE_DIR}/glsl/ DESTINATION ${SHAFTS_INSTALL_DATADIR}/glsl)
endif()

# The same install as a Debian package (.ci/run builds it and asks apt whether it
# would install it):  cd build && cpack   ->   build/shafts_0.1.0_amd64.deb
#   apt-get install ./build/shafts_0.1.0_amd64.deb
# Its library dependencies come from dpkg-shlibdeps (dpkg-dev); a Vulkan driver is
# named by hand (lavapipe or any other), and what only some commands use is recommended.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME shafts)
set(CPACK_PACKAGE_CONTACT "shafts developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Vulkan renderer of shafts of light in outdoor scenes (Moro et al. 2006)")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "mesa-vulkan-drivers | vulkan-icd")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3-matplotlib, glslang-tools")
include(CPack)

# ---------------------------------------------------------------------------
# Tests. Unit tests live beside the code they test (foo_test.cpp next to foo.cpp);
# GPU and command-line tests live in tests/. Every GPU test runs with the
# validation layer and synchronization validation on (SHAFTS_VALIDATE=1) and any
# message fails it. `ctest -L cpu` runs the tests that need no device.
enable_testing()
include(GoogleTest)

# shafts_test_executable(NAME LABEL SOURCES... LAYERS libraries): tests see
# every folder of the libraries they link, and tests/.
function(shafts_test_executable name label)
  cmake_parse_arguments(T "" "" "SOURCES;LAYERS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  shafts_view_dirs(dirs tests ${T_LAYERS})
  shafts_include_view(${name} ${dirs})
  target_link_libraries(${name} PRIVATE ${T_LAYERS} GTest::gtest_main)
  target_compile_options(${name} PRIVATE ${SHAFTS_WARNINGS})
  target_compile_definitions(${name} PRIVATE SHAFTS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  if(label STREQUAL "gpu")
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                         PROPERTIES LABELS gpu ENVIRONMENT "SHAFTS_VALIDATE=1")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${label})
  endif()
endfunction()

# The CPU layers' unit tests (no Vulkan loader: the sanitizer build runs these).
file(GLOB SHAFTS_CPU_TESTS CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/engine/graph/*_test.cpp ${CMAKE_SOURCE_DIR}/engine/core/*_test.cpp
     ${CMAKE_SOURCE_DIR}/engine/scene/*_test.cpp ${CMAKE_SOURCE_DIR}/engine/reference/*_test.cpp)
shafts_test_executable(shafts_cpu_tests cpu SOURCES ${SHAFTS_CPU_TESTS}
                       LAYERS shafts_graph shafts_reference)

# The frame's tests that need no device (its compiled graph, the slicing
# geometry, the command line's source lookup): CPU tests of the upper layers.
file(GLOB SHAFTS_FRAME_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/passes/*_test.cpp
     ${CMAKE_SOURCE_DIR}/engine/frame/*_test.cpp ${CMAKE_SOURCE_DIR}/engine/app/*_test.cpp
     ${CMAKE_SOURCE_DIR}/tests/frame_graph_test.cpp)
shafts_test_executable(shafts_frame_tests cpu SOURCES ${SHAFTS_FRAME_TESTS}
                       LAYERS shafts_app shafts_reference)

# GPU and command-line tests: tests/*_test.cpp, engine/vk/*_gpu_test.cpp.
file(GLOB SHAFTS_GPU_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*_test.cpp
     ${CMAKE_SOURCE_DIR}/engine/vk/*_gpu_test.cpp)
list(REMOVE_ITEM SHAFTS_GPU_TESTS ${CMAKE_SOURCE_DIR}/tests/frame_graph_test.cpp)
shafts_test_executable(shafts_gpu_tests gpu SOURCES ${SHAFTS_GPU_TESTS} ${SHAFTS_TEST_SHADER_REGISTRY}
                       LAYERS shafts_app shafts_reference)
add_dependencies(shafts_gpu_tests shafts_shaders)
target_compile_definitions(shafts_gpu_tests PRIVATE SHAFTS_BINARY="$<TARGET_FILE:shafts>")
# tests/install_test.cpp installs this build into a temporary prefix.
target_compile_definitions(shafts_gpu_tests PRIVATE SHAFTS_CMAKE="${CMAKE_COMMAND}"
                                                    SHAFTS_BUILD_DIR="${CMAKE_BINARY_DIR}")
add_dependencies(shafts_gpu_tests shafts)

# The sample-scene generator (scenes/generate.cpp): writes scenes/*.gltf and their data.
add_executable(shafts_scenegen scenes/generate.cpp)
shafts_include_view(shafts_scenegen engine/scene engine/core glsl)
target_link_libraries(shafts_scenegen PRIVATE shafts_scene)
target_compile_options(shafts_scenegen PRIVATE ${SHAFTS_WARNINGS})
# The regeneration test runs the generator and compares with the committed scenes.
add_dependencies(shafts_cpu_tests shafts_scenegen)
target_compile_definitions(shafts_cpu_tests PRIVATE SHAFTS_SCENEGEN="$<TARGET_FILE:shafts_scenegen>")
# The bad-scene tests (SceneBadInput.*) also run each file through `shafts render`
# (message and exit code as a user meets them; the binary needs no device
# for that). Not in the sanitizer build, which builds only the CPU tests and the
# generator (.ci/run): there they check the loader alone.
if(NOT SHAFTS_SANITIZE)
  add_dependencies(shafts_cpu_tests shafts)
  target_compile_definitions(shafts_cpu_tests PRIVATE SHAFTS_BINARY="$<TARGET_FILE:shafts>")
endif()

# The documents (each README.md): their generated tables, printed by a tool built beside the
# tests (tests/doc_tables.cpp; .ci/doc-tables splices and checks them), and their ```sh
# blocks, run by .ci/doc-test on lavapipe (label doc: not in `ctest -L cpu`). The scripts'
# own tests use scratch documents. Not in the sanitizer build, which builds the CPU tests only.
if(NOT SHAFTS_SANITIZE)
  add_executable(shafts_doc_tables tests/doc_tables.cpp)
  shafts_include_view(shafts_doc_tables ${SHAFTS_APP_DIRS})
  target_link_libraries(shafts_doc_tables PRIVATE shafts_app)
  target_compile_options(shafts_doc_tables PRIVATE ${SHAFTS_WARNINGS})
  add_dependencies(shafts_frame_tests shafts_doc_tables)
  set(SHAFTS_CI ${CMAKE_SOURCE_DIR}/.ci)
  add_test(NAME DocTables.AreAsGenerated COMMAND bash ${SHAFTS_CI}/doc-tables ${CMAKE_BINARY_DIR})
  add_test(NAME DocTables.ScriptOnScratchCopies
           COMMAND bash ${CMAKE_SOURCE_DIR}/tests/doc_tables_script_test.sh ${CMAKE_SOURCE_DIR}
                   ${CMAKE_BINARY_DIR})
  add_test(NAME DocTest.RunnerOnAScratchDocument
           COMMAND bash ${CMAKE_SOURCE_DIR}/tests/doc_test_runner_test.sh ${CMAKE_SOURCE_DIR}
                   ${CMAKE_BINARY_DIR})
  set_tests_properties(DocTables.AreAsGenerated DocTables.ScriptOnScratchCopies
                       DocTest.RunnerOnAScratchDocument PROPERTIES LABELS cpu)
  add_test(NAME DocTest.ReadmeShellBlocks COMMAND bash ${SHAFTS_CI}/doc-test ${CMAKE_BINARY_DIR})
  set_tests_properties(DocTest.ReadmeShellBlocks PROPERTIES LABELS doc TIMEOUT 600)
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
  foreach(lib shafts_graph shafts_core shafts_scene)
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link ${SHAFTS_FUZZ_SANITIZERS})
  endforeach()
  find_path(SHAFTS_STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)
  find_library(SHAFTS_STB_LIBRARY stb REQUIRED)
  add_executable(shafts_fuzz_scene_loader tests/fuzz_scene_loader.cpp)
  target_include_directories(shafts_fuzz_scene_loader SYSTEM PRIVATE ${SHAFTS_STB_INCLUDE_DIR})
  target_compile_options(shafts_fuzz_scene_loader PRIVATE ${SHAFTS_WARNINGS} -fsanitize=fuzzer
                         ${SHAFTS_FUZZ_SANITIZERS})
  target_link_options(shafts_fuzz_scene_loader PRIVATE -fsanitize=fuzzer,address,undefined)
  shafts_include_view(shafts_fuzz_scene_loader engine/scene engine/core glsl)
  target_link_libraries(shafts_fuzz_scene_loader PRIVATE shafts_scene ${SHAFTS_STB_LIBRARY})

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
