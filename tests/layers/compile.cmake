# The build itself refuses a back-edge: a scratch project of two modules (high uses low) built
# with core/cmake/layers.cmake compiles; once low.cpp includes high.h it does not (the include
# check turned off, so the compiler is what refuses it), and with the check on, configuring
# fails naming the file and the edge.
#   cmake -DLAYERS=<layers.cmake> -DGENERATOR=<gen> -DCXX=<compiler> -DWORK=<dir> -P compile.cmake
cmake_minimum_required(VERSION 3.25)
file(REMOVE_RECURSE ${WORK})
file(WRITE ${WORK}/CMakeLists.txt "cmake_minimum_required(VERSION 3.25)
project(layers_scratch CXX)
set(HEADMOTION_LAYER_SRC \${CMAKE_CURRENT_SOURCE_DIR}/src)
set(HEADMOTION_LAYER_INCLUDE \${CMAKE_CURRENT_SOURCE_DIR}/include)
include(${LAYERS})
headmotion_module(low  HEADERS low.h)
headmotion_module(high HEADERS high.h USES low)
headmotion_finish_modules(scratch_all)
")
file(WRITE ${WORK}/include/headmotion/low.h "#pragma once\nint low();\n")
file(WRITE ${WORK}/include/headmotion/high.h "#pragma once\n#include \"headmotion/low.h\"\nint high();\n")
file(WRITE ${WORK}/src/low/low.cpp "#include \"headmotion/low.h\"\nint low() { return 1; }\n")
file(WRITE ${WORK}/src/high/high.cpp "#include \"headmotion/high.h\"\nint high() { return low() + 1; }\n")

include(${CMAKE_CURRENT_LIST_DIR}/expect.cmake)
set(configure ${CMAKE_COMMAND} -S ${WORK} -B ${WORK}/build -G ${GENERATOR} -DCMAKE_CXX_COMPILER=${CXX})
set(build ${CMAKE_COMMAND} --build ${WORK}/build)

run_step(rc out ${configure})
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the scratch project does not configure:\n${out}")
endif()
run_step(rc out ${build})
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the scratch project without a back-edge does not build:\n${out}")
endif()

file(APPEND ${WORK}/src/low/low.cpp "#include \"headmotion/high.h\"\n")
run_step(rc out ${configure} -DHEADMOTION_LAYER_CHECK=OFF)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the scratch project does not configure with the check off:\n${out}")
endif()
run_step(rc out ${build})
if(rc EQUAL 0)
  message(FATAL_ERROR "low.cpp includes high.h (low does not use high) and still compiled")
endif()
if(NOT out MATCHES "low\\.cpp" OR NOT out MATCHES "headmotion/high\\.h")
  message(FATAL_ERROR "the build failed, but not naming low.cpp and headmotion/high.h:\n${out}")
endif()

run_step(rc out ${configure} -DHEADMOTION_LAYER_CHECK=ON)
expect_refused("configuring with the check on, low.cpp including high.h" "${rc}" "${out}"
               "core/src/low/low.cpp: includes headmotion/high.h: low -> high is not a declared dependency")
message(STATUS "the back-edge low -> high is refused by the compiler and by the check")
file(REMOVE_RECURSE ${WORK})
