# The core's layers: one library per module, each seeing only its own headers and those of the
# modules it declares, so an include that runs up the graph does not compile. Used by
# core/CMakeLists.txt (the module table) and by tests/layers/ (a scratch project with a planted
# back-edge).
#
#   headmotion_module(<name> HEADERS <h>... [USES <m>...] [PRIVATE <m>...] [DIRS <d>...] [LIBS <lib>...])
#     HEADERS  its public headers, files of ${HEADMOTION_LAYER_INCLUDE}/headmotion/
#     USES     modules its headers include (linked PUBLIC, so its users see them too)
#     PRIVATE  modules only its sources include (linked PRIVATE)
#     DIRS     its source folders under ${HEADMOTION_LAYER_SRC} (default: <name>); a folder that
#              does not exist yet is skipped, and a module with no sources and no headers yet
#              is left out (a USES of it is ignored) until they exist
#     LIBS     external libraries its sources use (PRIVATE)
#   headmotion_finish_modules(<interface target>)
#     links the declared modules, checks the graph and the includes (check_layers.cmake), writes
#     the table to ${CMAKE_BINARY_DIR}/layers/table.cmake for the ctest check, and makes
#     <interface target> an INTERFACE library linking every module.
#
# How the build enforces it: each module's headers are symlinked into
# ${CMAKE_BINARY_DIR}/layers/<name>/headmotion/ and that folder is the module's only include
# path, so `#include "headmotion/x.h"` resolves only for x.h of the module itself or of a module
# it reaches through USES/PRIVATE (PUBLIC include paths travel with PUBLIC links).

include_guard(GLOBAL)
include(${CMAKE_CURRENT_LIST_DIR}/check_layers.cmake)

set(HEADMOTION_LAYER_PREFIX "headmotion_" CACHE INTERNAL "")
option(HEADMOTION_LAYER_CHECK "Check the core's includes against its module table at configure time" ON)

function(headmotion_module name)
  cmake_parse_arguments(M "" "" "HEADERS;USES;PRIVATE;DIRS;LIBS" ${ARGN})
  if(M_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "headmotion_module(${name}): unknown arguments ${M_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT M_DIRS)
    set(M_DIRS ${name})
  endif()
  set(sources "")
  foreach(d ${M_DIRS})
    if(IS_DIRECTORY ${HEADMOTION_LAYER_SRC}/${d})
      file(GLOB s CONFIGURE_DEPENDS ${HEADMOTION_LAYER_SRC}/${d}/*.cpp)
      list(APPEND sources ${s})
    endif()
  endforeach()
  set(present "")
  set(missing "")
  foreach(h ${M_HEADERS})
    if(EXISTS ${HEADMOTION_LAYER_INCLUDE}/headmotion/${h})
      list(APPEND present ${h})
    else()
      list(APPEND missing ${h})
    endif()
  endforeach()
  set_property(GLOBAL APPEND PROPERTY HM_LAYER_DECLARED ${name})
  if(NOT sources AND NOT present)
    message(STATUS "layers: module ${name} has no sources or headers yet; left out")
    set_property(GLOBAL APPEND PROPERTY HM_LAYER_ABSENT ${name})
    return()
  endif()
  if(missing)
    message(FATAL_ERROR "core module ${name}: header(s) ${missing} not found in ${HEADMOTION_LAYER_INCLUDE}/headmotion")
  endif()

  # The module's own include folder: its headers only.
  set(inc ${CMAKE_BINARY_DIR}/layers/${name})
  file(REMOVE_RECURSE ${inc})
  file(MAKE_DIRECTORY ${inc}/headmotion)
  foreach(h ${present})
    file(CREATE_LINK ${HEADMOTION_LAYER_INCLUDE}/headmotion/${h} ${inc}/headmotion/${h} SYMBOLIC)
  endforeach()

  set(target ${HEADMOTION_LAYER_PREFIX}${name})
  if(sources)
    add_library(${target} STATIC ${sources})
    target_include_directories(${target} PUBLIC ${inc})
    target_link_libraries(${target} PUBLIC ${HEADMOTION_LAYER_COMMON_LIBS} PRIVATE ${M_LIBS})
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE ${inc})
    target_link_libraries(${target} INTERFACE ${HEADMOTION_LAYER_COMMON_LIBS})
  endif()

  set_property(GLOBAL APPEND PROPERTY HM_LAYER_MODULES ${name})
  set_property(GLOBAL PROPERTY HM_LAYER_${name}_HEADERS ${present})
  set_property(GLOBAL PROPERTY HM_LAYER_${name}_USES ${M_USES})
  set_property(GLOBAL PROPERTY HM_LAYER_${name}_PRIVATE ${M_PRIVATE})
  set_property(GLOBAL PROPERTY HM_LAYER_${name}_DIRS ${M_DIRS})
  set_property(GLOBAL PROPERTY HM_LAYER_${name}_HAS_SOURCES ${sources})
endfunction()

function(headmotion_finish_modules interface_target)
  get_property(modules GLOBAL PROPERTY HM_LAYER_MODULES)
  get_property(absent GLOBAL PROPERTY HM_LAYER_ABSENT)
  get_property(declared GLOBAL PROPERTY HM_LAYER_DECLARED)
  set(table "# Written by core/cmake/layers.cmake from core/CMakeLists.txt's module table.\n")
  string(APPEND table "set(HM_MODULES \"${modules}\")\nset(HM_ABSENT \"${absent}\")\n")
  foreach(m ${modules})
    foreach(key HEADERS USES PRIVATE DIRS)
      get_property(v GLOBAL PROPERTY HM_LAYER_${m}_${key})
      set(${key} ${v})
      string(APPEND table "set(HM_${m}_${key} \"${v}\")\n")
    endforeach()
    foreach(key USES PRIVATE)
      foreach(d ${${key}})
        if(NOT d IN_LIST declared)
          message(FATAL_ERROR "core module ${m}: ${key} names ${d}, which is not a module of the table")
        endif()
      endforeach()
    endforeach()
    list(REMOVE_ITEM USES ${absent})
    list(REMOVE_ITEM PRIVATE ${absent})
    list(TRANSFORM USES PREPEND ${HEADMOTION_LAYER_PREFIX})
    list(TRANSFORM PRIVATE PREPEND ${HEADMOTION_LAYER_PREFIX})
    get_property(has_sources GLOBAL PROPERTY HM_LAYER_${m}_HAS_SOURCES)
    if(has_sources)
      target_link_libraries(${HEADMOTION_LAYER_PREFIX}${m} PUBLIC ${USES} PRIVATE ${PRIVATE})
    else()
      target_link_libraries(${HEADMOTION_LAYER_PREFIX}${m} INTERFACE ${USES} ${PRIVATE})
    endif()
  endforeach()
  file(WRITE ${CMAKE_BINARY_DIR}/layers/table.cmake "${table}")

  if(HEADMOTION_LAYER_CHECK)
    include(${CMAKE_BINARY_DIR}/layers/table.cmake)
    headmotion_check_layers(${HEADMOTION_LAYER_SRC} ${HEADMOTION_LAYER_INCLUDE} errors)
    if(errors)
      list(JOIN errors "\n  " text)
      message(FATAL_ERROR "core layers (core/CMakeLists.txt's module table):\n  ${text}")
    endif()
  endif()

  add_library(${interface_target} INTERFACE)
  set(all ${modules})
  list(TRANSFORM all PREPEND ${HEADMOTION_LAYER_PREFIX})
  target_link_libraries(${interface_target} INTERFACE ${all})
endfunction()
