# build/headmotion-gui: GLFW + Dear ImGui (Debian's 1.86, GLFW and OpenGL3 backends inside
# libimgui.a) on the headmotion_render library, linked against libGL (never OSMesa); sound
# through PortAudio (a silent clock when no device opens).
find_package(OpenGL REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)
pkg_check_modules(PORTAUDIO REQUIRED IMPORTED_TARGET portaudio-2.0)  # Debian: portaudio19-dev

set(HM_GUI_DIR ${CMAKE_CURRENT_SOURCE_DIR})
# The UI (everything but the GUI's entry point) is compiled once and linked twice: into the
# windowed GUI (GLFW, libGL) and into build/headmotion for the headless `screenshot` (EGL or
# OSMesa, app/cli/cmd_screenshot.cpp). Its GL calls go through gl.h's table, loaded by whoever
# made the context.
file(GLOB HM_GUI_SOURCES CONFIGURE_DEPENDS ${HM_GUI_DIR}/*.cpp)
list(REMOVE_ITEM HM_GUI_SOURCES ${HM_GUI_DIR}/main.cpp)
add_library(headmotion_ui OBJECT ${HM_GUI_SOURCES})
target_include_directories(headmotion_ui PUBLIC ${HM_GUI_DIR} /usr/include/imgui/backends)
target_link_libraries(headmotion_ui PUBLIC headmotion_args headmotion_render headmotion_video headmotion_core PkgConfig::IMGUI PkgConfig::PORTAUDIO)

add_executable(headmotion-gui ${HM_GUI_DIR}/main.cpp)
target_link_libraries(headmotion-gui PRIVATE headmotion_ui PkgConfig::GLFW OpenGL::GL ${CMAKE_DL_LIBS})
set_target_properties(headmotion-gui PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# Headless: Dear ImGui's OpenGL3 backend compiled here with no loader of its own (its GL calls
# go through gl.h's table, from EGL or OSMesa), so libimgui.a's copy, which dlopens libGL, is
# never linked.
set(HM_IMGUI_GL3 /usr/share/doc/libimgui-dev/examples/backends/imgui_impl_opengl3.cpp)
target_sources(headmotion PRIVATE ${HM_IMGUI_GL3})
set_source_files_properties(${HM_IMGUI_GL3} TARGET_DIRECTORY headmotion PROPERTIES COMPILE_OPTIONS
  "-DIMGUI_IMPL_OPENGL_LOADER_CUSTOM;-include;${CMAKE_SOURCE_DIR}/app/render/gl.h;-w")
target_link_libraries(headmotion PRIVATE headmotion_ui)
target_compile_definitions(headmotion PRIVATE HEADMOTION_HAVE_UI=1)

if(HEADMOTION_TESTS)
  add_executable(test_gui ${CMAKE_SOURCE_DIR}/tests/gui/test_gui.cpp)
  target_link_libraries(test_gui PRIVATE headmotion_test_support headmotion_render headmotion_video headmotion_core GTest::gtest_main)
  add_dependencies(test_gui headmotion-gui)
  set_target_properties(test_gui PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  gtest_discover_tests(test_gui DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

  # The UI state without a window (drops, runs, Cancel); libGL only resolves the UI's GL calls.
  add_executable(test_app_state ${CMAKE_SOURCE_DIR}/tests/gui/test_app_state.cpp)
  target_link_libraries(test_app_state PRIVATE headmotion_test_support headmotion_ui OpenGL::GL GTest::gtest_main)
  add_dependencies(test_app_state headmotion)
  set_target_properties(test_app_state PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  gtest_discover_tests(test_app_state DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

  # The audio clock's arithmetic fed hostile devices, the keys as events, the camera from the
  # mouse (no window, no sound).
  add_executable(test_gui_input ${CMAKE_SOURCE_DIR}/tests/gui/test_stream_clock.cpp ${CMAKE_SOURCE_DIR}/tests/gui/test_key_events.cpp
    ${CMAKE_SOURCE_DIR}/tests/gui/test_camera_input.cpp ${CMAKE_SOURCE_DIR}/tests/gui/test_layout.cpp
    ${CMAKE_SOURCE_DIR}/tests/gui/test_draw_damage.cpp ${CMAKE_SOURCE_DIR}/tests/gui/test_live_capture.cpp)
  target_link_libraries(test_gui_input PRIVATE headmotion_test_support headmotion_ui OpenGL::GL GTest::gtest_main)
  set_target_properties(test_gui_input PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  gtest_discover_tests(test_gui_input DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)

  # Sync with a sound server that plays in real time (JACK's dummy driver through ALSA, as a
  # sound card would be reached): see the script.
  add_test(NAME Gui.HeadsFollowTheSoundAJackServerPlays COMMAND bash ${CMAKE_SOURCE_DIR}/bench/av_sync.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(Gui.HeadsFollowTheSoundAJackServerPlays PROPERTIES
    ENVIRONMENT BENCH_NO_INSTALL=1 SKIP_RETURN_CODE 77 TIMEOUT 180 RUN_SERIAL TRUE)
endif()

if(HEADMOTION_TESTS)
  # The canvas against a full redraw, headless (OSMesa), with the OpenGL3 backend built as for
  # build/headmotion.
  add_executable(test_frame_canvas ${CMAKE_SOURCE_DIR}/tests/gui/test_frame_canvas.cpp ${HM_IMGUI_GL3})
  set_source_files_properties(${HM_IMGUI_GL3} TARGET_DIRECTORY test_frame_canvas PROPERTIES COMPILE_OPTIONS
    "-DIMGUI_IMPL_OPENGL_LOADER_CUSTOM;-include;${CMAKE_SOURCE_DIR}/app/render/gl.h;-w")
  target_link_libraries(test_frame_canvas PRIVATE headmotion_ui headmotion_headless GTest::gtest_main)
  set_target_properties(test_frame_canvas PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  gtest_discover_tests(test_frame_canvas DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
endif()
