find_package(GTest REQUIRED)
# The display tests read the screen back from their own X server (tests/x_server.cpp).
pkg_check_modules(X11 REQUIRED IMPORTED_TARGET x11)
file(GLOB HOLOCAST_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# test_usb_mock.cpp runs inside umockdev-wrapper: its own executable, at the end of this file.
list(FILTER HOLOCAST_TEST_SOURCES EXCLUDE REGEX ".*/test_usb_mock\\.cpp$")
# The CPU layers' tests (cgh/ and anim/ only, no Vulkan, no display, no CLI): their own binary,
# which links no Vulkan and runs where there is no Vulkan driver at all (ctest -L cpu).
set(HOLOCAST_CPU_TESTS test_bvh test_bvh_refit test_faults_gltf test_gltf_compression
    test_gltf_import test_hologram_fast_cpu test_image_quality test_outputs test_propagation
    test_scene_builder test_shading test_units
    test_validator_corpus test_watertight)
list(TRANSFORM HOLOCAST_CPU_TESTS PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
list(TRANSFORM HOLOCAST_CPU_TESTS APPEND .cpp)
list(REMOVE_ITEM HOLOCAST_TEST_SOURCES ${HOLOCAST_CPU_TESTS})
add_executable(holocast_cpu_tests ${HOLOCAST_CPU_TESTS})
target_include_directories(holocast_cpu_tests PRIVATE ${PROJECT_SOURCE_DIR})
# meshoptimizer and Draco: the compression tests encode their files with them.
target_link_libraries(holocast_cpu_tests PRIVATE holocast_anim holocast_cgh GTest::gtest_main
  TinyGLTF::TinyGLTF PkgConfig::STB PkgConfig::XXHASH meshoptimizer::meshoptimizer draco::draco)
target_compile_definitions(holocast_cpu_tests PRIVATE
  HOLOCAST_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data" HOLOCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(holocast_cpu_tests PRIVATE -Wno-restrict)
endif()
add_executable(holocast_tests ${HOLOCAST_TEST_SOURCES})
# The tests include their own helpers as "tests/...".
target_include_directories(holocast_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(holocast_tests PRIVATE holocast_cli GTest::gtest_main
  TinyGLTF::TinyGLTF PkgConfig::STB PkgConfig::XXHASH PkgConfig::X11)
target_compile_definitions(holocast_tests PRIVATE
  HOLOCAST_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  HOLOCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HOLOCAST_CLI="$<TARGET_FILE:holocast>")
add_dependencies(holocast_tests holocast)
# test_demo.cpp runs the interactive demo's executable.
target_compile_definitions(holocast_tests PRIVATE HOLOCAST_DEMO="$<TARGET_FILE:holocast-demo>")
add_dependencies(holocast_tests holocast-demo)
# GCC 12's -Wrestrict misfires on `"literal" + std::string` chains at -O2 (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(holocast_tests PRIVATE -Wno-restrict)
endif()
include(GoogleTest)
# Every Vulkan test runs with the Khronos validation layer and fails on any message.
# Labels: cpu (no Vulkan), gpu (a Vulkan device: lavapipe in CI), display (an X server and a
# Vulkan device), usb (umockdev); `ctest -L cpu` runs without any Vulkan driver. faults: the
# tests named Faults* (tests/test_faults.cpp and the faults of each sink and of the importer),
# beside their kind's label: `ctest -L faults` runs them all. gtest_discover_tests cannot pass a
# list of labels through to the tests it finds, so faults_labels.cmake sets them after.
gtest_discover_tests(holocast_cpu_tests TEST_FILTER "-Faults*" PROPERTIES LABELS cpu DISCOVERY_TIMEOUT 60)
gtest_discover_tests(holocast_cpu_tests TEST_FILTER "Faults*" PROPERTIES LABELS cpu
  TEST_LIST holocast_faults_cpu DISCOVERY_TIMEOUT 60)
gtest_discover_tests(holocast_tests TEST_FILTER "-Display*:Demo.*:Faults*"
  PROPERTIES ENVIRONMENT "HOLOCAST_VALIDATION=1" LABELS gpu
  DISCOVERY_TIMEOUT 60)
gtest_discover_tests(holocast_tests TEST_FILTER "Faults*-FaultsDisplay*"
  PROPERTIES ENVIRONMENT "HOLOCAST_VALIDATION=1" LABELS gpu
  TEST_LIST holocast_faults_gpu DISCOVERY_TIMEOUT 60)
gtest_discover_tests(holocast_tests TEST_FILTER "Display*:Demo.*"
  PROPERTIES ENVIRONMENT "HOLOCAST_VALIDATION=1" LABELS display
  DISCOVERY_TIMEOUT 60)
gtest_discover_tests(holocast_tests TEST_FILTER "FaultsDisplay*"
  PROPERTIES ENVIRONMENT "HOLOCAST_VALIDATION=1" LABELS display
  TEST_LIST holocast_faults_display DISCOVERY_TIMEOUT 60)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/faults_labels.cmake [=[
foreach(kind cpu gpu display)
  foreach(test IN LISTS holocast_faults_${kind})
    set_tests_properties("${test}" PROPERTIES LABELS "${kind};faults")
  endforeach()
endforeach()
]=])
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/faults_labels.cmake)

# The libusb path end to end against umockdev (test_usb_mock.cpp): its own executable, run
# inside umockdev-wrapper, which preloads libumockdev-preload.so before the process starts.
# Without HOLOCAST_USB_MOCK_CLI its tests of the command line are left out and the CLI is not
# built for it (scripts/test's ASan tree builds only the libraries below the device layer).
option(HOLOCAST_USB_MOCK_CLI "The USB mock tests also run the holocast command line" ON)
pkg_check_modules(UMOCKDEV REQUIRED IMPORTED_TARGET umockdev-1.0)
find_program(UMOCKDEV_WRAPPER umockdev-wrapper REQUIRED)
add_executable(holocast_usb_mock_tests test_usb_mock.cpp)
target_include_directories(holocast_usb_mock_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(holocast_usb_mock_tests PRIVATE holocast_device PkgConfig::UMOCKDEV
  GTest::gtest_main)
target_compile_definitions(holocast_usb_mock_tests PRIVATE
  HOLOCAST_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
if(HOLOCAST_USB_MOCK_CLI)
  target_compile_definitions(holocast_usb_mock_tests PRIVATE HOLOCAST_CLI="$<TARGET_FILE:holocast>")
  add_dependencies(holocast_usb_mock_tests holocast)
endif()
add_test(NAME usb_mock COMMAND ${UMOCKDEV_WRAPPER} $<TARGET_FILE:holocast_usb_mock_tests>
  --gtest_filter=-FaultsUsbMock.*)
set_tests_properties(usb_mock PROPERTIES TIMEOUT 300 LABELS usb)
# The controller unplugged mid-transfer and mid-stream: the faults of the USB sink.
add_test(NAME usb_mock_faults COMMAND ${UMOCKDEV_WRAPPER} $<TARGET_FILE:holocast_usb_mock_tests>
  --gtest_filter=FaultsUsbMock.*)
set_tests_properties(usb_mock_faults PROPERTIES TIMEOUT 300 LABELS "usb;faults")

# The layering (cmake/check_layers.cmake): every include of the library points down; and the check
# itself, on a tree with one deliberate upward include, names that file and line and fails.
add_test(NAME layers COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
                             -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)
add_test(NAME layers_check_catches_upward_include
         COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/data/layers-bad
                 -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)
set_tests_properties(layers_check_catches_upward_include PROPERTIES WILL_FAIL TRUE)
add_test(NAME layers_check_names_file_and_line
         COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/data/layers-bad
                 -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake)
set_tests_properties(layers_check_names_file_and_line PROPERTIES PASS_REGULAR_EXPRESSION
  "anim/bad.h:3: includes holocast/gpu/vulkan_context.h: anim may include only cgh anim")
set_tests_properties(layers layers_check_catches_upward_include layers_check_names_file_and_line
  PROPERTIES LABELS cpu)
