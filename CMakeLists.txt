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

# Reproducibility (SPEC §9): no fused multiply-add contraction anywhere, so the double reference
# and the watertight edge functions round exactly as written.
add_compile_options(-ffp-contract=off -Wall -Wextra -Wpedantic)
if(HOLOCAST_WERROR)
  add_compile_options(-Werror)
endif()

# --- dependencies: all Debian 12 packages (README lists why each is here) -----------------------
find_package(Vulkan REQUIRED COMPONENTS glslangValidator)
find_package(glm REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
# KISS FFT (BSD-3-Clause) for the CPU propagation path; VkFFT (MIT) runs it on the GPU.
pkg_check_modules(KISSFFT REQUIRED IMPORTED_TARGET kissfft-float)
# GLFW (zlib licence) opens the display sink's fullscreen window on the SLM's monitor.
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)

# --- shaders: GLSL -> SPIR-V at build time, embedded as uint32_t arrays --------------------------
set(HOLOCAST_SHADER_DIR ${CMAKE_BINARY_DIR}/shaders)
file(MAKE_DIRECTORY ${HOLOCAST_SHADER_DIR})
# holocast_shader(NAME [SUFFIX S DEFINES D...]): a second compilation of the same source with
# preprocessor defines (e.g. the float-float variant, SUFFIX _ff DEFINES HOLOCAST_FP64=0), as
# its own symbol NAME_S (hologram_comp_ff).
function(holocast_shader name)
  cmake_parse_arguments(ARG "" "SUFFIX" "DEFINES" ${ARGN})
  set(src ${CMAKE_SOURCE_DIR}/gpu/shaders/${name})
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
    COMMAND Vulkan::glslangValidator -V --target-env vulkan1.2 -I${CMAKE_SOURCE_DIR} ${defines}
            --depfile ${spv}.d -o ${spv} ${src}
    DEPFILE ${spv}.d
    DEPENDS ${src}
    COMMENT "glslang: ${name}")
  add_custom_command(
    OUTPUT ${header}
    COMMAND ${CMAKE_COMMAND} -DSPV=${spv} -DHEADER=${header} -DSYMBOL=${symbol}
            -P ${CMAKE_SOURCE_DIR}/cmake/embed_spirv.cmake
    DEPENDS ${spv} ${CMAKE_SOURCE_DIR}/cmake/embed_spirv.cmake)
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

# --- libraries -------------------------------------------------------------------------------------
file(GLOB HOLOCAST_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/runtime/*.cpp)
add_library(holocast_core STATIC ${HOLOCAST_CORE_SOURCES})
# The fast CPU pass's batched loops vectorize only without errno from sqrt and without the
# assumption that a division may trap: neither changes an IEEE result (no contraction, no
# reassociation; -ffp-contract=off stays), docs/precision.md.
set_source_files_properties(${CMAKE_SOURCE_DIR}/runtime/hologram_fast_cpu.cpp PROPERTIES
                            COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
target_include_directories(holocast_core PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(holocast_core PUBLIC glm::glm nlohmann_json::nlohmann_json
  PRIVATE TinyGLTF::TinyGLTF PkgConfig::STB PkgConfig::XXHASH PkgConfig::KISSFFT Threads::Threads)

# anim/: the animation runtime (glTF animation, skins, morphs, BVH refit per frame).
file(GLOB HOLOCAST_ANIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/anim/*.cpp)
if(HOLOCAST_ANIM_SOURCES)
  add_library(holocast_anim STATIC ${HOLOCAST_ANIM_SOURCES})
  target_include_directories(holocast_anim PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(holocast_anim PUBLIC holocast_core)
else()
  add_library(holocast_anim INTERFACE)
endif()

file(GLOB HOLOCAST_GPU_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/gpu/*.cpp)
add_library(holocast_gpu STATIC ${HOLOCAST_GPU_SOURCES})
add_dependencies(holocast_gpu holocast_shaders)
target_include_directories(holocast_gpu PUBLIC ${CMAKE_SOURCE_DIR} PRIVATE ${HOLOCAST_SHADER_DIR})
target_link_libraries(holocast_gpu PUBLIC holocast_core Vulkan::Vulkan)
# `VkFooCreateInfo info{VK_STRUCTURE_TYPE_...}` zero-fills the rest on purpose.
target_compile_options(holocast_gpu PRIVATE -Wno-missing-field-initializers)
# VkFFT (MIT; Debian libvkfft-dev, header-only) for the propagation pass: only
# gpu/propagation_pass.cpp includes vkFFT.h, as a system header (its own warnings stay out of
# -Werror). Its Vulkan backend generates GLSL at run time and compiles it with glslang's C
# interface (Debian glslang-dev 12): glslang, its SPIR-V back end, and the default resource limits
# (for the pass's own small shader, compiled the same way).
find_path(VKFFT_INCLUDE_DIR vkFFT.h REQUIRED)
find_package(glslang CONFIG REQUIRED)
target_include_directories(holocast_gpu SYSTEM PRIVATE ${VKFFT_INCLUDE_DIR})
target_link_libraries(holocast_gpu PRIVATE glslang::glslang glslang::SPIRV
  glslang::glslang-default-resource-limits)

# device/: frame sinks (files, null; display and USB come with their layers).
file(GLOB HOLOCAST_DEVICE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/device/*.cpp)
add_library(holocast_device STATIC ${HOLOCAST_DEVICE_SOURCES})
target_include_directories(holocast_device PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(holocast_device PUBLIC holocast_core Vulkan::Vulkan PRIVATE PkgConfig::GLFW PkgConfig::XXHASH PkgConfig::STB)
# device/display.cpp: `VkFooCreateInfo info{VK_STRUCTURE_TYPE_...}` zero-fills the rest on purpose.
set_source_files_properties(${CMAKE_SOURCE_DIR}/device/display.cpp PROPERTIES COMPILE_OPTIONS -Wno-missing-field-initializers)
# device/profiles/*.json: the built-in SLM profiles, embedded in the library at build time
# (device/slm_profile.h), so the binary finds them wherever it runs.
file(GLOB HOLOCAST_SLM_PROFILES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/device/profiles/*.json)
set(HOLOCAST_SLM_PROFILES_HEADER ${CMAKE_BINARY_DIR}/generated/slm_profiles_embedded.h)
add_custom_command(
  OUTPUT ${HOLOCAST_SLM_PROFILES_HEADER}
  COMMAND ${CMAKE_COMMAND} -DDIR=${CMAKE_SOURCE_DIR}/device/profiles
          -DHEADER=${HOLOCAST_SLM_PROFILES_HEADER} -P ${CMAKE_SOURCE_DIR}/cmake/embed_profiles.cmake
  DEPENDS ${HOLOCAST_SLM_PROFILES} ${CMAKE_SOURCE_DIR}/cmake/embed_profiles.cmake
  COMMENT "embedding SLM profiles")
add_custom_target(holocast_slm_profiles DEPENDS ${HOLOCAST_SLM_PROFILES_HEADER})
add_dependencies(holocast_device holocast_slm_profiles)
target_include_directories(holocast_device PRIVATE ${CMAKE_BINARY_DIR}/generated)
# gpu/slm_encode_pass implements device/slm_encoding's contract on the device.
target_link_libraries(holocast_gpu PUBLIC holocast_device)

# libusb-1.0 (LGPL-2.1+, Debian libusb-1.0-0-dev): the USB control channel (device/usb.cpp).
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
target_link_libraries(holocast_device PRIVATE PkgConfig::LIBUSB)

file(GLOB HOLOCAST_SAMPLES_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/samples/*.cpp)
list(FILTER HOLOCAST_SAMPLES_SOURCES EXCLUDE REGEX ".*/make_.*\\.cpp$")
list(FILTER HOLOCAST_SAMPLES_SOURCES EXCLUDE REGEX ".*/holocast_demo\\.cpp$")  # an executable, below
add_library(holocast_samples STATIC ${HOLOCAST_SAMPLES_SOURCES})
target_include_directories(holocast_samples PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(holocast_samples PUBLIC holocast_core PRIVATE TinyGLTF::TinyGLTF PkgConfig::STB)

add_executable(make_pyramids samples/make_pyramids.cpp)
target_link_libraries(make_pyramids PRIVATE holocast_samples)

# runtime/engine/: the streaming engine's frame loop (animation -> hologram pass -> encode -> sinks).
file(GLOB HOLOCAST_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/runtime/engine/*.cpp)
add_library(holocast_engine STATIC ${HOLOCAST_ENGINE_SOURCES})
target_include_directories(holocast_engine PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(holocast_engine PUBLIC holocast_gpu holocast_anim holocast_device Threads::Threads)

# The command line: the render job (scene -> geometry -> BVH -> hologram -> files) and commands.
file(GLOB HOLOCAST_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/runtime/cli/*.cpp)
list(FILTER HOLOCAST_CLI_SOURCES EXCLUDE REGEX ".*/main\\.cpp$")
add_library(holocast_cli STATIC ${HOLOCAST_CLI_SOURCES})
target_link_libraries(holocast_cli PUBLIC holocast_engine holocast_gpu holocast_anim holocast_samples holocast_device
  CLI11::CLI11 PRIVATE PkgConfig::STB)
target_compile_definitions(holocast_cli PRIVATE HOLOCAST_VERSION="${PROJECT_VERSION}"
  HOLOCAST_DEFAULT_SCENE="${CMAKE_SOURCE_DIR}/samples/scenes/pyramids.gltf"
  HOLOCAST_BENCH_SCENE="${CMAKE_SOURCE_DIR}/samples/scenes/pyramids.gltf"
  HOLOCAST_ANIM_BENCH_SCENE="${CMAKE_SOURCE_DIR}/tests/data/gltf-samples/CesiumMan/CesiumMan.glb"
  HOLOCAST_FOX_SCENE="${CMAKE_SOURCE_DIR}/tests/data/gltf-samples/Fox/Fox.glb")

add_executable(holocast runtime/cli/main.cpp)
target_link_libraries(holocast PRIVATE holocast_cli)

# samples/holocast_demo.cpp: the interactive demo (issue 6, point 6), a GLFW control window with
# an OpenGL preview (legacy glDrawPixels; Mesa's llvmpipe draws it under Xorg's dummy driver).
find_package(OpenGL REQUIRED)
add_executable(holocast-demo samples/holocast_demo.cpp)
target_link_libraries(holocast-demo PRIVATE holocast_cli holocast_engine holocast_samples PkgConfig::GLFW OpenGL::GL)
target_compile_definitions(holocast-demo PRIVATE
  HOLOCAST_DEFAULT_SCENE="${CMAKE_SOURCE_DIR}/samples/scenes/pyramids.gltf")

if(HOLOCAST_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(holocast_microbench bench/microbench.cpp)
  target_link_libraries(holocast_microbench PRIVATE holocast_gpu holocast_samples benchmark::benchmark)
endif()
