# The layering check (cmake -DROOT=DIR -P cmake/check_layers.cmake): reads every #include of the
# library's sources under DIR and fails, naming the file and line, where one points up or
# sideways. The layers, bottom to top, and what each may include:
#   cgh             cgh                       the ground: scene, physics, CPU reference, files
#   anim            cgh anim                  knows neither gpu nor device
#   gpu             cgh gpu                   knows neither anim nor device
#   device          cgh gpu device            knows no anim
#   runtime/engine  all of the library but the CLI
#   runtime/cli     the library
#   samples         the library (through its installed include paths, as any user would)
# A library header is included as "holocast/<layer>/<file>"; "<layer>/<file>" without the
# prefix, or anything under tests/ or samples/ from the library, is an error too. Generated
# headers (the shaders' SPIR-V, the embedded SLM profiles) have no folder and are not checked.
cmake_minimum_required(VERSION 3.25)

if(NOT ROOT)
  message(FATAL_ERROR "check_layers: give -DROOT=<source tree>")
endif()

set(layers cgh anim gpu device runtime/engine runtime/cli samples)
set(may_cgh cgh)
set(may_anim cgh anim)
set(may_gpu cgh gpu)
set(may_device cgh gpu device)
set(may_runtime/engine cgh anim gpu device runtime/engine)
set(may_runtime/cli cgh anim gpu device runtime/engine runtime/cli)
set(may_samples cgh anim gpu device runtime/engine runtime/cli samples)

# The layer of a path relative to the root ("" for none).
function(layer_of path out)
  set(result "")
  foreach(l ${layers})
    string(LENGTH "${l}/" n)
    string(SUBSTRING "${path}" 0 ${n} head)
    if(head STREQUAL "${l}/")
      set(result ${l})
    endif()
  endforeach()
  if(result STREQUAL "" AND (path MATCHES "^runtime/" OR path MATCHES "^tests/"))
    string(REGEX MATCH "^[a-z]+" result "${path}")
  endif()
  set(${out} "${result}" PARENT_SCOPE)
endfunction()

set(violations "")
set(files 0)
foreach(top cgh anim gpu device runtime samples)
  file(GLOB_RECURSE sources RELATIVE ${ROOT} ${ROOT}/${top}/*.h ${ROOT}/${top}/*.cpp)
  foreach(rel ${sources})
    layer_of("${rel}" from)
    if(from STREQUAL "" OR from STREQUAL "runtime")
      string(APPEND violations "${rel}: not in a layer (runtime/ holds only engine/ and cli/)\n")
      continue()
    endif()
    math(EXPR files "${files} + 1")
    file(STRINGS ${ROOT}/${rel} lines)
    set(number 0)
    foreach(line IN LISTS lines)
      math(EXPR number "${number} + 1")
      if(NOT line MATCHES "^[ \t]*#[ \t]*include[ \t]*[\"<]([^\">]+)[\">]")
        continue()
      endif()
      set(target "${CMAKE_MATCH_1}")
      if(target MATCHES "^holocast/(.*)$")
        layer_of("${CMAKE_MATCH_1}" to)
        if(to STREQUAL "" OR to STREQUAL "runtime" OR to STREQUAL "tests" OR to STREQUAL "samples")
          string(APPEND violations "${rel}:${number}: includes ${target}: not a library header\n")
        elseif(NOT to IN_LIST may_${from})
          string(REPLACE ";" " " may "${may_${from}}")
          string(APPEND violations "${rel}:${number}: includes ${target}: ${from} may include only ${may}\n")
        endif()
      else()
        layer_of("${target}" to)
        if(NOT to STREQUAL "")
          string(APPEND violations "${rel}:${number}: includes ${target}: write holocast/${target} (library headers) or nothing under tests/ and samples/\n")
        endif()
      endif()
    endforeach()
  endforeach()
endforeach()

if(NOT violations STREQUAL "")
  string(REGEX MATCHALL "\n" count "${violations}")
  list(LENGTH count count)
  message(NOTICE "${violations}")
  message(FATAL_ERROR "check_layers: ${count} include(s) against the layering (above)")
endif()
message(STATUS "check_layers: ${files} files, every include points down")
