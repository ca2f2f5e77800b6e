# libFuzzer targets, one per parser: HOLOCAST_FUZZ=ON with clang (scripts/fuzz runs them for a
# while, scripts/test replays their corpora and regression files once). Each fuzz_NAME.cpp feeds
# its input to the entry point the command line uses, and fails on anything but a clean
# holocast::Error (spec §10): a crash, an ASan or UBSan report, a leak, an exception of another
# type, or an output that breaks its parser's contract.

# The DLPC900 codecs are pure (device/dlpc900.h, device/erle.h); the rest of device/ needs
# Vulkan, GLFW and libusb, which the fuzz tree does not build.
add_library(holocast_fuzz_device STATIC ${PROJECT_SOURCE_DIR}/device/dlpc900.cpp
                                        ${PROJECT_SOURCE_DIR}/device/erle.cpp)
target_link_libraries(holocast_fuzz_device PUBLIC holocast_cgh)

# Debian ships tinygltf and stb_image prebuilt (libtinygltf.so, libstb), where neither coverage
# nor ASan reaches: their implementations are compiled here, instrumented, and the executables'
# own definitions take precedence over the shared libraries' when they are linked.
add_library(holocast_fuzz_third_party OBJECT third_party.cpp)
target_link_libraries(holocast_fuzz_third_party PRIVATE TinyGLTF::TinyGLTF PkgConfig::STB
                                                        nlohmann_json::nlohmann_json)
# Not our code: no warnings. And stb_image 2.27 copies the first IDAT chunk of a PNG with
# memcpy(NULL, p, 0) when that chunk is empty (valid PNG; a no-op in glibc), which UBSan's
# nonnull-attribute check would report as a crash of every target that reads a PNG.
target_compile_options(holocast_fuzz_third_party PRIVATE -w -fno-sanitize=nonnull-attribute)

set(HOLOCAST_FUZZ_TARGETS gltf_import hologram_input slm_profile phase_lut correction_map units
    dlpc900_reply erle)
set(HOLOCAST_FUZZ_EXECUTABLES)
foreach(name ${HOLOCAST_FUZZ_TARGETS})
  add_executable(fuzz_${name} fuzz_${name}.cpp $<TARGET_OBJECTS:holocast_fuzz_third_party>)
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(fuzz_${name} PRIVATE holocast_anim holocast_fuzz_device PkgConfig::STB)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  list(APPEND HOLOCAST_FUZZ_EXECUTABLES fuzz_${name})
endforeach()
add_custom_target(holocast_fuzz DEPENDS ${HOLOCAST_FUZZ_EXECUTABLES})
