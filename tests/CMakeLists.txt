find_package(GTest REQUIRED)
file(GLOB HOLOCAST_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(holocast_tests ${HOLOCAST_TEST_SOURCES})
target_link_libraries(holocast_tests PRIVATE holocast_cli holocast_samples GTest::gtest_main
  TinyGLTF::TinyGLTF PkgConfig::STB PkgConfig::XXHASH)
target_compile_definitions(holocast_tests PRIVATE
  HOLOCAST_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  HOLOCAST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  HOLOCAST_CLI="$<TARGET_FILE:holocast>")
add_dependencies(holocast_tests holocast)
# GCC 12's -Wrestrict misfires on `"literal" + std::string` chains at -O2 (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(holocast_tests PRIVATE -Wno-restrict)
endif()
include(GoogleTest)
# Every Vulkan test runs with the Khronos validation layer and fails on any message.
gtest_discover_tests(holocast_tests
  PROPERTIES ENVIRONMENT "HOLOCAST_VALIDATION=1"
  DISCOVERY_TIMEOUT 60)
