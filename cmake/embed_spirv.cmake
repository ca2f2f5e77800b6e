# Turns a SPIR-V binary into a C++ header with a uint32_t array (little-endian words).
file(READ ${SPV} bytes HEX)
string(LENGTH "${bytes}" hexLength)
math(EXPR wordCount "${hexLength} / 8")
string(REGEX REPLACE "(..)(..)(..)(..)" "0x\\4\\3\\2\\1u," words "${bytes}")
string(REGEX REPLACE "((0x........u,){8})" "\\1\n" words "${words}")
file(WRITE ${HEADER} "// Generated from ${SPV}; do not edit.\n#pragma once\n#include <cstdint>\n"
  "inline constexpr uint32_t ${SYMBOL}_spv[] = {\n${words}};\n"
  "inline constexpr unsigned ${SYMBOL}_spv_words = ${wordCount};\n")
