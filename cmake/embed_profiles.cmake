# Turns every DIR/*.json into a C++ header of {name, text} pairs (name = the file's stem), the
# text as a byte array (no escaping rules to get wrong). Included by cgh/slm_profile.cpp only.
file(GLOB files ${DIR}/*.json)
list(SORT files)
set(body "")
set(table "")
set(index 0)
foreach(file ${files})
  get_filename_component(name ${file} NAME)
  string(REGEX REPLACE "\\.json$" "" stem ${name})
  file(READ ${file} bytes HEX)
  string(REGEX REPLACE "(..)" "0x\\1," bytes "${bytes}")
  string(APPEND body "inline constexpr unsigned char kSlmProfileText${index}[] = {\n${bytes}0x00};\n")
  string(APPEND table "    {\"${stem}\", kSlmProfileText${index}, sizeof(kSlmProfileText${index}) - 1},\n")
  math(EXPR index "${index} + 1")
endforeach()
file(WRITE ${HEADER}.tmp "// Generated from ${DIR}/*.json by cmake/embed_profiles.cmake; do not edit.\n"
  "#pragma once\n#include <cstddef>\n${body}"
  "struct EmbeddedSlmProfile { const char* name; const unsigned char* text; std::size_t size; };\n"
  "inline constexpr EmbeddedSlmProfile kEmbeddedSlmProfiles[] = {\n${table}};\n"
  "inline constexpr std::size_t kEmbeddedSlmProfileCount = ${index};\n")
file(RENAME ${HEADER}.tmp ${HEADER})
