cmake_minimum_required(VERSION 3.25)
project(headmotion VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# -march=native is right where the README builds on the machine that runs it; packaged
# binaries use the portable x86-64-v3 level instead.
set(HEADMOTION_ARCH "native" CACHE STRING "CPU level: native, x86-64-v3 or none")
option(HEADMOTION_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(HEADMOTION_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(HEADMOTION_TESTS "Build the tests" ON)

if(NOT HEADMOTION_ARCH STREQUAL "none")
  add_compile_options(-march=${HEADMOTION_ARCH})
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# Eigen's own threading would cut a product's sums by its core count; the engine threads over
# fixed chunks instead, so results do not depend on the thread count. Every target, so every
# translation unit sees the same Eigen.
add_compile_definitions(EIGEN_DONT_PARALLELIZE)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 false positives inside Eigen's AVX-512 kernels and libstdc++'s string concatenation.
  add_compile_options(-Wno-array-bounds -Wno-stringop-overflow -Wno-restrict -Wno-maybe-uninitialized)
endif()
if(HEADMOTION_SANITIZE OR HEADMOTION_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(HEADMOTION_FUZZ)
  # Coverage instrumentation for everything the fuzzers reach; the fuzz mains add -fsanitize=fuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(SAMPLERATE REQUIRED IMPORTED_TARGET samplerate)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
if(HEADMOTION_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# ../shared (the real take and the head asset) is found here by default; HEADMOTION_SHARED
# in the environment overrides it at run time.
get_filename_component(HEADMOTION_SHARED_DEFAULT "${CMAKE_SOURCE_DIR}/../shared" ABSOLUTE)

# ---- core: no OpenGL, no windows; a library per module (core/CMakeLists.txt) ----------------
add_subdirectory(core)
# The build's own paths (source, ../shared, the executables the tests run) live in one generated
# header, included only by the few files that need them, so the rest of the build does not depend
# on where the tree was checked out.
file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/generated/build_paths.h CONTENT "#pragma once
#define HEADMOTION_SOURCE_DIR \"${CMAKE_SOURCE_DIR}\"
#define HEADMOTION_SHARED_DEFAULT \"${HEADMOTION_SHARED_DEFAULT}\"
#define HEADMOTION_TEST_DATA \"${CMAKE_SOURCE_DIR}/tests/data\"
#define HEADMOTION_GOLDEN_DIR \"${CMAKE_SOURCE_DIR}/tests/render/golden\"
#define HEADMOTION_FALLBACK_HEAD \"${CMAKE_SOURCE_DIR}/assets/fallback_head.glb\"
#define HEADMOTION_SHADER_DIR \"${CMAKE_SOURCE_DIR}/shaders\"
#define HEADMOTION_CLI \"$<TARGET_FILE:headmotion>\"
#define HEADMOTION_GUI \"$<$<TARGET_EXISTS:headmotion-gui>:$<TARGET_FILE:headmotion-gui>>\"
#define HEADMOTION_MAKE_FALLBACK_HEAD \"$<$<TARGET_EXISTS:make_fallback_head>:$<TARGET_FILE:make_fallback_head>>\"
")

# ---- the command line -----------------------------------------------------------------------
# app/args: the option parser and its exit codes (docs/conventions.md), one for the CLI's
# commands and the viewer alike.
add_library(headmotion_args STATIC ${CMAKE_SOURCE_DIR}/app/args/args.cpp)
target_include_directories(headmotion_args PUBLIC ${CMAKE_SOURCE_DIR}/app/args)
target_link_libraries(headmotion_args PUBLIC headmotion_core)
file(GLOB HEADMOTION_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/app/cli/*.cpp)
add_executable(headmotion ${HEADMOTION_CLI_SOURCES})
target_link_libraries(headmotion PRIVATE headmotion_args headmotion_core)

# ---- the tests' helpers, compiled once for every test folder -------------------------------
if(HEADMOTION_TESTS)
  add_library(headmotion_test_support STATIC ${CMAKE_SOURCE_DIR}/tests/support/test_support.cpp
    ${CMAKE_SOURCE_DIR}/tests/support/test_avatar.cpp)
  target_include_directories(headmotion_test_support PUBLIC ${CMAKE_SOURCE_DIR}/tests/support)
  target_link_libraries(headmotion_test_support PUBLIC headmotion_core)
endif()

# ---- rendering (OpenGL through EGL or OSMesa for the CLI, GLFW for the GUI): app/render owns it
if(EXISTS ${CMAKE_SOURCE_DIR}/app/render/CMakeLists.txt)
  add_subdirectory(app/render)
endif()
if(EXISTS ${CMAKE_SOURCE_DIR}/app/gui/CMakeLists.txt)
  add_subdirectory(app/gui)
endif()

# ---- tests ----------------------------------------------------------------------------------
if(HEADMOTION_TESTS)
  file(GLOB HEADMOTION_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/test_*.cpp)
  foreach(src ${HEADMOTION_TEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE headmotion_test_support headmotion_core GTest::gtest_main)
    add_dependencies(${name} headmotion)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
  endforeach()
endif()

# ---- test labels -----------------------------------------------------------------------------
# A test whose name starts with Slow_ (TEST(Experiment, Slow_...)) trains networks or runs whole
# experiments: tests/label_tests.cmake labels it `slow`, and scripts/test.sh runs it in the
# Release stage only (it says why). ctest reads the file in each folder after that folder's
# discovered tests exist, so it sees their names.
if(HEADMOTION_TESTS)
  foreach(dir ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/app/render ${CMAKE_SOURCE_DIR}/app/gui)
    if(EXISTS ${dir}/CMakeLists.txt)
      set_property(DIRECTORY ${dir} APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_SOURCE_DIR}/tests/label_tests.cmake)
    endif()
  endforeach()
endif()

# ---- fuzzers (clang -fsanitize=fuzzer) ------------------------------------------------------
if(HEADMOTION_FUZZ)
  file(GLOB HEADMOTION_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/fuzz/fuzz_*.cpp)
  foreach(src ${HEADMOTION_FUZZ_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE headmotion_core)
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

# ---- benchmarks (bench/*.cpp with their own main; run by the bench/*.sh scripts) ------------
option(HEADMOTION_BENCH "Build the benchmark programs" ON)
if(HEADMOTION_BENCH)
  file(GLOB HEADMOTION_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*_bench.cpp)
  foreach(src ${HEADMOTION_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE headmotion_core)
  endforeach()
endif()
