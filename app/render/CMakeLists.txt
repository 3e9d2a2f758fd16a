# Rendering: glTF heads (headmotion_render, GL called through gl.h's table, no GL library
# linked), the headless contexts, EGL or OSMesa, chosen by headless_gl.h (headmotion_headless),
# the FFmpeg encoder (headmotion_video), the frame loop of a rendered clip
# (headmotion_clip), the fallback-head tool, and what build/headmotion's `render` and `mushra`
# (app/cli) link.
find_package(TinyGLTF REQUIRED)
find_package(meshoptimizer REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)  # Debian: libegl-dev (glvnd)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavcodec libavformat libswscale libavutil)
find_path(GLM_INCLUDE_DIR glm/glm.hpp REQUIRED)

set(HM_RENDER_DIR ${CMAKE_CURRENT_SOURCE_DIR})

add_library(headmotion_render STATIC
  ${HM_RENDER_DIR}/gl_loader.cpp
  ${HM_RENDER_DIR}/head_model.cpp
  ${HM_RENDER_DIR}/renderer.cpp
  ${HM_RENDER_DIR}/compose.cpp
  ${HM_RENDER_DIR}/assets.cpp
  ${HM_RENDER_DIR}/blinks.cpp
  ${HM_RENDER_DIR}/fxaa.cpp
  ${HM_RENDER_DIR}/anti_aliasing.cpp)
target_include_directories(headmotion_render PUBLIC ${HM_RENDER_DIR} ${GLM_INCLUDE_DIR})
target_link_libraries(headmotion_render PUBLIC headmotion_core PRIVATE TinyGLTF::TinyGLTF meshoptimizer::meshoptimizer PkgConfig::STB)
# stb_easy_font is a header of static functions, not all of them used.
set_source_files_properties(${HM_RENDER_DIR}/compose.cpp PROPERTIES COMPILE_OPTIONS "-Wno-unused-function")

add_library(headmotion_headless STATIC ${HM_RENDER_DIR}/osmesa_context.cpp ${HM_RENDER_DIR}/egl_context.cpp ${HM_RENDER_DIR}/headless_gl.cpp)
target_include_directories(headmotion_headless PUBLIC ${HM_RENDER_DIR})
target_link_libraries(headmotion_headless PUBLIC headmotion_render PkgConfig::OSMESA PkgConfig::EGL)

add_library(headmotion_video STATIC ${HM_RENDER_DIR}/video_writer.cpp)
target_include_directories(headmotion_video PUBLIC ${HM_RENDER_DIR})
target_link_libraries(headmotion_video PUBLIC headmotion_core Threads::Threads PRIVATE PkgConfig::FFMPEG PkgConfig::STB)

# The frame loop of `render` and `mushra`: heads posed, drawn, read back, labelled, encoded.
add_library(headmotion_clip STATIC ${HM_RENDER_DIR}/clip_renderer.cpp)
target_include_directories(headmotion_clip PUBLIC ${HM_RENDER_DIR})
target_link_libraries(headmotion_clip PUBLIC headmotion_render headmotion_video)

# The fallback head: committed as assets/fallback_head.glb; `cmake --build B --target
# fallback_head_asset` regenerates it.
add_executable(make_fallback_head ${HM_RENDER_DIR}/make_fallback_head.cpp)
target_compile_options(make_fallback_head PRIVATE -ffp-contract=off)
add_custom_target(fallback_head_asset
  COMMAND make_fallback_head ${CMAKE_SOURCE_DIR}/assets/fallback_head.glb
  COMMENT "Writing assets/fallback_head.glb")

target_link_libraries(headmotion PRIVATE headmotion_clip headmotion_headless)
target_compile_definitions(headmotion PRIVATE HEADMOTION_HAVE_RENDER=1)

if(HEADMOTION_TESTS)
  foreach(name test_render test_render_cli test_clip_renderer test_framing test_eyes test_fxaa test_headless_gl)
    add_executable(${name} ${CMAKE_SOURCE_DIR}/tests/render/${name}.cpp)
    target_link_libraries(${name} PRIVATE headmotion_test_support headmotion_clip headmotion_headless GTest::gtest_main)
    add_dependencies(${name} headmotion make_fallback_head)
    set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  endforeach()
endif()
