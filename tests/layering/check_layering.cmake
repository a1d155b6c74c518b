# Fails when a source of renderer/ includes a folder of renderer/ that its own folder may not
# depend on, naming each such file and include (or when renderer/ includes Qt). Run by ctest as:
# cmake -DSOURCE=<tree> -P check_layering.cmake
#
# The layering graph of renderer/'s folders: each folder may include its own headers and those
# of the folders after its colon, nothing else. The graph must stay acyclic (checked below), so
# core/ is the bottom layer and nothing is both above and below another folder. A new folder
# of renderer/ needs its line here.
cmake_minimum_required(VERSION 3.25)
set(layers
  "core:"
  "procedural: core"
  "bvh: core"
  "kernels: core"
  "io: core procedural"
  "render: core bvh kernels"
  "session: core io render"
)

set(folders)
foreach(layer IN LISTS layers)
  string(REGEX MATCH "^([a-z_0-9]+):(.*)$" parsed "${layer}")
  if(NOT parsed)
    message(FATAL_ERROR "bad line '${layer}' in the layering graph, must be 'folder: deps...'")
  endif()
  set(folder "${CMAKE_MATCH_1}")
  string(STRIP "${CMAKE_MATCH_2}" deps)
  string(REPLACE " " ";" deps "${deps}")
  list(APPEND folders ${folder})
  set(deps_${folder} ${deps})
endforeach()

# Every dependency is a folder of the graph, and the graph has no cycle: peel off folders whose
# dependencies are all peeled already; whatever cannot be peeled lies on a cycle.
foreach(folder IN LISTS folders)
  foreach(dep IN LISTS deps_${folder})
    if(NOT dep IN_LIST folders)
      message(FATAL_ERROR "the layering graph lets ${folder} depend on ${dep}, which has no line")
    endif()
  endforeach()
endforeach()
set(peeled)
set(left ${folders})
while(left)
  set(progress FALSE)
  foreach(folder IN LISTS left)
    set(ready TRUE)
    foreach(dep IN LISTS deps_${folder})
      if(NOT dep IN_LIST peeled)
        set(ready FALSE)
      endif()
    endforeach()
    if(ready)
      list(APPEND peeled ${folder})
      list(REMOVE_ITEM left ${folder})
      set(progress TRUE)
    endif()
  endforeach()
  if(NOT progress)
    list(JOIN left ", " left)
    message(FATAL_ERROR "the layering graph has a cycle (folders on it or above it: ${left})")
  endif()
endwhile()

# Every folder of renderer/ has a line.
file(GLOB entries LIST_DIRECTORIES true "${SOURCE}/renderer/*")
foreach(entry IN LISTS entries)
  if(IS_DIRECTORY "${entry}")
    get_filename_component(name "${entry}" NAME)
    if(NOT name IN_LIST folders)
      message(FATAL_ERROR "renderer/${name} is not in the layering graph of "
                          "tests/layering/check_layering.cmake: add its line")
    endif()
  endif()
endforeach()

set(violations)
set(checked 0)
foreach(folder IN LISTS folders)
  file(GLOB_RECURSE sources "${SOURCE}/renderer/${folder}/*.h" "${SOURCE}/renderer/${folder}/*.cpp")
  foreach(f IN LISTS sources)
    math(EXPR checked "${checked} + 1")
    file(RELATIVE_PATH rel "${SOURCE}" "${f}")
    file(STRINGS "${f}" includes REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]")
    foreach(line IN LISTS includes)
      string(REGEX MATCH "include[ \t]*[<\"]([^>\"]*)[>\"]" found "${line}")
      set(header "${CMAKE_MATCH_1}")
      if(header MATCHES "^Q[A-Za-z]*(/|$)")
        list(APPEND violations "${rel} includes ${header} (renderer/ never includes Qt)")
        continue()
      endif()
      if(NOT header MATCHES "^([a-z_0-9]+)/")
        continue()
      endif()
      set(target "${CMAKE_MATCH_1}")
      if(NOT target IN_LIST folders OR target STREQUAL folder OR target IN_LIST deps_${folder})
        continue()
      endif()
      set(may "${deps_${folder}}")
      string(REPLACE ";" "/, " may "${may}")
      if(may STREQUAL "")
        set(may "may include no other folder")
      else()
        set(may "may include only ${may}/")
      endif()
      list(APPEND violations "${rel} includes ${header} (${folder}/ ${may})")
    endforeach()
  endforeach()
endforeach()

if(violations)
  list(JOIN violations "\n  " listing)
  message(FATAL_ERROR "includes against the layering graph of renderer/:\n  ${listing}")
endif()
message(STATUS "the includes of all ${checked} sources of renderer/ follow the layering graph")
