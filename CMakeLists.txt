cmake_minimum_required(VERSION 3.25)
project(holocast VERSION 0.1.0 DESCRIPTION "Real-time ray-casting CGH with occlusion" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HOLOCAST_WERROR "Treat warnings as errors (CI sets this)" OFF)
option(HOLOCAST_TESTS "Build the tests" ON)
option(HOLOCAST_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only; scripts/fuzz)" OFF)

# Reproducibility (SPEC §9): no fused multiply-add contraction anywhere, so the double reference
# and the watertight edge functions round exactly as written.
add_compile_options(-ffp-contract=off -Wall -Wextra -Wpedantic)
if(HOLOCAST_WERROR)
  add_compile_options(-Werror)
endif()
# The fuzz tree (tests/fuzz/CMakeLists.txt): every library it builds is instrumented for
# libFuzzer's coverage and checked by ASan and UBSan, so a report anywhere below a parser is a
# crash of its fuzz target.
if(HOLOCAST_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HOLOCAST_FUZZ needs clang (CC=clang CXX=clang++): libFuzzer is clang's")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# --- dependencies: all Debian 12 packages (README lists why each is here) -----------------------
find_package(Vulkan REQUIRED COMPONENTS glslangValidator)
find_package(glm REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(TinyGLTF REQUIRED)
# Compressed glTF meshes: EXT_meshopt_compression and KHR_draco_mesh_compression.
find_package(meshoptimizer CONFIG REQUIRED)
find_package(draco CONFIG REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
# KISS FFT (BSD-3-Clause) for the CPU propagation path; VkFFT (MIT) runs it on the GPU.
pkg_check_modules(KISSFFT REQUIRED IMPORTED_TARGET kissfft-float)
# GLFW (zlib licence) opens the display sink's fullscreen window on the SLM's monitor.
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)

# --- shaders: GLSL -> SPIR-V at build time, embedded as uint32_t arrays --------------------------
set(HOLOCAST_SHADER_DIR ${PROJECT_BINARY_DIR}/shaders)
file(MAKE_DIRECTORY ${HOLOCAST_SHADER_DIR})
# holocast_shader(NAME [SUFFIX S DEFINES D...]): a second compilation of the same source with
# preprocessor defines (e.g. the float-float variant, SUFFIX _ff DEFINES HOLOCAST_FP64=0), as
# its own symbol NAME_S (hologram_comp_ff).
function(holocast_shader name)
  cmake_parse_arguments(ARG "" "SUFFIX" "DEFINES" ${ARGN})
  set(src ${PROJECT_SOURCE_DIR}/gpu/shaders/${name})
  set(spv ${HOLOCAST_SHADER_DIR}/${name}${ARG_SUFFIX}.spv)
  string(REPLACE "." "_" symbol ${name})
  set(symbol ${symbol}${ARG_SUFFIX})
  set(header ${HOLOCAST_SHADER_DIR}/${symbol}.h)
  set(defines)
  foreach(d ${ARG_DEFINES})
    list(APPEND defines -D${d})
  endforeach()
  add_custom_command(
    OUTPUT ${spv}
    COMMAND Vulkan::glslangValidator -V --target-env vulkan1.2 -I${PROJECT_SOURCE_DIR} ${defines}
            --depfile ${spv}.d -o ${spv} ${src}
    DEPFILE ${spv}.d
    DEPENDS ${src}
    COMMENT "glslang: ${name}")
  add_custom_command(
    OUTPUT ${header}
    COMMAND ${CMAKE_COMMAND} -DSPV=${spv} -DHEADER=${header} -DSYMBOL=${symbol}
            -P ${PROJECT_SOURCE_DIR}/cmake/embed_spirv.cmake
    DEPENDS ${spv} ${PROJECT_SOURCE_DIR}/cmake/embed_spirv.cmake)
  set(HOLOCAST_SHADER_HEADERS ${HOLOCAST_SHADER_HEADERS} ${header} PARENT_SCOPE)
endfunction()
holocast_shader(hologram.comp)
holocast_shader(hologram_coherent.comp)
holocast_shader(kinoform.comp)
holocast_shader(slm_encode.comp)
holocast_shader(hologram_resolve.comp)
holocast_shader(hologram_plain.comp)
# Devices without shaderFloat64: the exact path in float-float (docs/precision.md).
holocast_shader(hologram.comp SUFFIX _ff DEFINES HOLOCAST_FP64=0)
holocast_shader(hologram_coherent.comp SUFFIX _ff DEFINES HOLOCAST_FP64=0)
holocast_shader(hologram_resolve.comp SUFFIX _ff DEFINES HOLOCAST_FP64=0)
add_custom_target(holocast_shaders DEPENDS ${HOLOCAST_SHADER_HEADERS})

# --- libraries: one per layer, each linking only the layers below it -----------------------------
# cgh/     the ground: scene model, glTF import and export, geometry, BVH, fan, physics, the CPU
#          reference and fast path, propagation, reconstruction, the SLM encoding contract, files
# anim/    on cgh: animation sampling, pose, skin and morph, posed geometry, AnimatedScene
# gpu/     on cgh: the Vulkan context, kernels and passes
# device/  on cgh and gpu: sinks, display output, USB control
# runtime/ on all: engine/ (frame loop, stride controller) and cli/ (the holocast commands)
# Public headers are included as "holocast/<layer>/<file>.h", in the build tree through the
# links under ${PROJECT_BINARY_DIR}/include/holocast and installed under include/holocast.
set(HOLOCAST_LAYERS cgh anim gpu device runtime)
set(HOLOCAST_INCLUDE_DIR ${PROJECT_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${HOLOCAST_INCLUDE_DIR}/holocast)
foreach(layer ${HOLOCAST_LAYERS})
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${layer} ${HOLOCAST_INCLUDE_DIR}/holocast/${layer} SYMBOLIC)
endforeach()

function(holocast_layer target dir)
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${dir}/*.cpp)
  list(FILTER sources EXCLUDE REGEX ".*/main\\.cpp$")
  add_library(${target} STATIC ${sources})
  add_library(holocast::${target} ALIAS ${target})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${HOLOCAST_INCLUDE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${target} POSITION_INDEPENDENT_CODE ON)
endfunction()
include(GNUInstallDirs)

holocast_layer(holocast_cgh cgh)
set_source_files_properties(${PROJECT_SOURCE_DIR}/cgh/hologram_fast_cpu.cpp PROPERTIES
                            COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
target_link_libraries(holocast_cgh PUBLIC glm::glm nlohmann_json::nlohmann_json
  PRIVATE TinyGLTF::TinyGLTF meshoptimizer::meshoptimizer draco::draco PkgConfig::STB PkgConfig::XXHASH PkgConfig::KISSFFT Threads::Threads)
# The built-in SLM profiles (cgh/slm_profiles/*.json), embedded in the library.
file(GLOB HOLOCAST_SLM_PROFILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cgh/slm_profiles/*.json)
set(HOLOCAST_SLM_PROFILES_HEADER ${PROJECT_BINARY_DIR}/generated/slm_profiles_embedded.h)
add_custom_command(
  OUTPUT ${HOLOCAST_SLM_PROFILES_HEADER}
  COMMAND ${CMAKE_COMMAND} -DDIR=${PROJECT_SOURCE_DIR}/cgh/slm_profiles
          -DHEADER=${HOLOCAST_SLM_PROFILES_HEADER} -P ${PROJECT_SOURCE_DIR}/cmake/embed_profiles.cmake
  DEPENDS ${HOLOCAST_SLM_PROFILES} ${PROJECT_SOURCE_DIR}/cmake/embed_profiles.cmake
  COMMENT "embedding SLM profiles")
add_custom_target(holocast_slm_profiles DEPENDS ${HOLOCAST_SLM_PROFILES_HEADER})
add_dependencies(holocast_cgh holocast_slm_profiles)
target_include_directories(holocast_cgh PRIVATE ${PROJECT_BINARY_DIR}/generated)

holocast_layer(holocast_anim anim)
target_link_libraries(holocast_anim PUBLIC holocast_cgh)

holocast_layer(holocast_gpu gpu)
add_dependencies(holocast_gpu holocast_shaders)
target_include_directories(holocast_gpu PRIVATE ${HOLOCAST_SHADER_DIR})
target_link_libraries(holocast_gpu PUBLIC holocast_cgh Vulkan::Vulkan)
target_compile_options(holocast_gpu PRIVATE -Wno-missing-field-initializers)
find_path(VKFFT_INCLUDE_DIR vkFFT.h REQUIRED)
find_package(glslang CONFIG REQUIRED)
target_include_directories(holocast_gpu SYSTEM PRIVATE ${VKFFT_INCLUDE_DIR})
target_link_libraries(holocast_gpu PRIVATE glslang::glslang glslang::SPIRV
  glslang::glslang-default-resource-limits)

pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
holocast_layer(holocast_device device)
target_link_libraries(holocast_device PUBLIC holocast_cgh holocast_gpu
  PRIVATE PkgConfig::GLFW PkgConfig::XXHASH PkgConfig::STB PkgConfig::LIBUSB)
set_source_files_properties(${PROJECT_SOURCE_DIR}/device/display.cpp PROPERTIES COMPILE_OPTIONS -Wno-missing-field-initializers)

holocast_layer(holocast_engine runtime/engine)
target_link_libraries(holocast_engine PUBLIC holocast_gpu holocast_anim holocast_device Threads::Threads)

holocast_layer(holocast_cli runtime/cli)
target_link_libraries(holocast_cli PUBLIC holocast_engine CLI11::CLI11 PRIVATE PkgConfig::STB)
target_compile_definitions(holocast_cli PRIVATE HOLOCAST_VERSION="${PROJECT_VERSION}")

# holocast::holocast: everything but the command line.
add_library(holocast_lib INTERFACE)
add_library(holocast::holocast ALIAS holocast_lib)
set_target_properties(holocast_lib PROPERTIES EXPORT_NAME holocast)
target_link_libraries(holocast_lib INTERFACE holocast_engine)

# The scenes the commands use by default (the README render, the benches' models), found at run
# time beside the executable (share/holocast in the build tree, ../share/holocast installed):
# nothing compiled in points into the source tree.
set(HOLOCAST_SCENE_FILES
  ${PROJECT_SOURCE_DIR}/samples/scenes/pyramids.gltf
  ${PROJECT_SOURCE_DIR}/tests/data/gltf-samples/Fox/Fox.glb
  ${PROJECT_SOURCE_DIR}/tests/data/gltf-samples/CesiumMan/CesiumMan.glb)
set(HOLOCAST_SCENE_LICENCES
  ${PROJECT_SOURCE_DIR}/tests/data/gltf-samples/SOURCES.md)
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/share/holocast/scenes)
foreach(f ${HOLOCAST_SCENE_FILES} ${HOLOCAST_SCENE_LICENCES})
  configure_file(${f} ${PROJECT_BINARY_DIR}/share/holocast/scenes/ COPYONLY)
endforeach()

add_executable(holocast runtime/cli/main.cpp)
target_link_libraries(holocast PRIVATE holocast_cli)

find_package(OpenGL REQUIRED)
add_executable(holocast-demo samples/holocast_demo.cpp)
target_link_libraries(holocast-demo PRIVATE holocast_cli PkgConfig::GLFW OpenGL::GL)

add_executable(make_pyramids samples/make_pyramids.cpp)
target_link_libraries(make_pyramids PRIVATE holocast_cgh)

# --- install: cmake --install BUILD --prefix P; find_package(holocast) then finds P -------------
include(CMakePackageConfigHelpers)
foreach(layer ${HOLOCAST_LAYERS})
  install(DIRECTORY ${layer}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/holocast/${layer}
          FILES_MATCHING PATTERN "*.h")
endforeach()
install(TARGETS holocast_lib holocast_cgh holocast_anim holocast_gpu holocast_device holocast_engine
                holocast_cli
        EXPORT holocastTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS holocast holocast-demo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${HOLOCAST_SCENE_FILES} ${HOLOCAST_SCENE_LICENCES}
        DESTINATION ${CMAKE_INSTALL_DATADIR}/holocast/scenes)
install(EXPORT holocastTargets NAMESPACE holocast:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/holocast)
configure_package_config_file(cmake/holocastConfig.cmake.in
  ${PROJECT_BINARY_DIR}/holocastConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/holocast)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/holocastConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/holocastConfig.cmake ${PROJECT_BINARY_DIR}/holocastConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/holocast)

# --- Python: the holocast module (python/), on Debian's pybind11-dev and python3-dev -------------
# Debian's /usr/bin/python3 unless Python_EXECUTABLE says otherwise: its python3-numpy is what the
# module is built for and tested with, whatever python3 comes first in PATH (a pyenv's, say).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
endif()
find_package(Python 3.8 QUIET COMPONENTS Interpreter Development.Module)
if(Python_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
option(HOLOCAST_PYTHON "Build the Python module (needs pybind11-dev, python3-dev)" ${pybind11_FOUND})
if(HOLOCAST_PYTHON)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "HOLOCAST_PYTHON: pybind11 or Python's headers not found (apt-get install pybind11-dev python3-dev)")
  endif()
  message(STATUS "holocast Python module for ${Python_EXECUTABLE} (${Python_VERSION})")
  add_subdirectory(python)
endif()

if(HOLOCAST_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HOLOCAST_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(holocast_microbench bench/microbench.cpp)
  target_link_libraries(holocast_microbench PRIVATE holocast_gpu benchmark::benchmark)
endif()
