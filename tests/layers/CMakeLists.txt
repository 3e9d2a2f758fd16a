# The core's layers: the tree follows core/CMakeLists.txt's module table, and a planted
# back-edge, app header, OpenGL include or cycle is refused with a message naming the file and
# the edge, by the include check and by the compiler itself.
set(check ${CMAKE_SOURCE_DIR}/core/cmake/check_layers.cmake)
set(table ${CMAKE_BINARY_DIR}/layers/table.cmake)
add_test(NAME Layers.CoreFollowsItsModuleTable
  COMMAND ${CMAKE_COMMAND} -DTABLE=${table} -DSRC=${CMAKE_SOURCE_DIR}/core/src -DINCLUDE=${CMAKE_SOURCE_DIR}/core/include -P ${check})
foreach(plant source_back_edge header_back_edge pipeline_back_edge folder_back_edge sweep_back_edge app_header opengl unowned_header cycle)
  add_test(NAME Layers.Planted_${plant}
    COMMAND ${CMAKE_COMMAND} -DPLANT=${plant} -DTABLE=${table} -DCORE=${CMAKE_SOURCE_DIR}/core -DCHECK=${check}
            -DWORK=${CMAKE_CURRENT_BINARY_DIR}/${plant} -P ${CMAKE_CURRENT_SOURCE_DIR}/planted.cmake)
endforeach()
add_test(NAME Layers.CompilerRefusesBackEdge
  COMMAND ${CMAKE_COMMAND} -DLAYERS=${CMAKE_SOURCE_DIR}/core/cmake/layers.cmake "-DGENERATOR=${CMAKE_GENERATOR}"
          -DCXX=${CMAKE_CXX_COMPILER} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/scratch -P ${CMAKE_CURRENT_SOURCE_DIR}/compile.cmake)
