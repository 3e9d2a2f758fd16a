# build/headmotion-gui: GLFW + Dear ImGui (Debian's 1.86, GLFW and OpenGL3 backends inside
# libimgui.a) on the headmotion_render library, linked against libGL (never OSMesa); sound
# through PortAudio (a silent clock when no device opens).
find_package(OpenGL REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)
pkg_check_modules(PORTAUDIO REQUIRED IMPORTED_TARGET portaudio-2.0)  # Debian: portaudio19-dev

set(HM_GUI_DIR ${CMAKE_CURRENT_SOURCE_DIR})
file(GLOB HM_GUI_SOURCES CONFIGURE_DEPENDS ${HM_GUI_DIR}/*.cpp)
add_executable(headmotion-gui ${HM_GUI_SOURCES})
target_include_directories(headmotion-gui PRIVATE ${HM_GUI_DIR} /usr/include/imgui/backends)
target_link_libraries(headmotion-gui PRIVATE headmotion_render headmotion_video headmotion_core
                      PkgConfig::IMGUI PkgConfig::GLFW PkgConfig::PORTAUDIO OpenGL::GL ${CMAKE_DL_LIBS})
set_target_properties(headmotion-gui PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

if(HEADMOTION_TESTS)
  add_executable(test_gui ${CMAKE_SOURCE_DIR}/tests/gui/test_gui.cpp ${CMAKE_SOURCE_DIR}/tests/support/test_support.cpp)
  target_include_directories(test_gui PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
  target_link_libraries(test_gui PRIVATE headmotion_render headmotion_video headmotion_core GTest::gtest_main)
  target_compile_definitions(test_gui PRIVATE
    HEADMOTION_CLI="$<TARGET_FILE:headmotion>"
    HEADMOTION_GUI="$<TARGET_FILE:headmotion-gui>"
    HEADMOTION_FALLBACK_HEAD="${CMAKE_SOURCE_DIR}/assets/fallback_head.glb")
  add_dependencies(test_gui headmotion-gui)
  set_target_properties(test_gui PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  gtest_discover_tests(test_gui DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endif()
