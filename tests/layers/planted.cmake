# A copy of the core passes the layer check; the same copy with one planted fault (PLANT) fails
# it, naming the file and the edge.
#   cmake -DPLANT=<kind> -DTABLE=<build>/layers/table.cmake -DCORE=<core> -DCHECK=<check_layers.cmake> -DWORK=<dir> -P planted.cmake
cmake_minimum_required(VERSION 3.25)
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
file(COPY ${CORE}/src ${CORE}/include DESTINATION ${WORK})
file(COPY ${TABLE} DESTINATION ${WORK})
set(table ${WORK}/table.cmake)

include(${CMAKE_CURRENT_LIST_DIR}/expect.cmake)
set(check_command ${CMAKE_COMMAND} -DTABLE=${table} -DSRC=${WORK}/src -DINCLUDE=${WORK}/include -P ${CHECK})

run_step(rc out ${check_command})
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the unchanged copy of the core already fails the check:\n${out}")
endif()

if(PLANT STREQUAL "source_back_edge")    # a low module's source includes a higher module's header
  file(APPEND ${WORK}/src/audio/audio.cpp "#include \"headmotion/experiment.h\"\n")
  set(expect "core/src/audio/audio.cpp: includes headmotion/experiment.h: audio -> experiment is not a declared dependency")
elseif(PLANT STREQUAL "header_back_edge")  # a header includes one its module may not see
  file(APPEND ${WORK}/include/headmotion/metrics.h "#include \"headmotion/models.h\"\n")
  set(expect "core/include/headmotion/metrics.h: includes headmotion/models.h: metrics -> models is not a declared dependency")
elseif(PLANT STREQUAL "pipeline_back_edge")  # a stage reaches up to the runner that calls it
  file(APPEND ${WORK}/src/pipeline/stages.cpp "#include \"headmotion/experiment.h\"\n")
  set(expect "core/src/pipeline/stages.cpp: includes headmotion/experiment.h: pipeline -> experiment is not a declared dependency")
elseif(PLANT STREQUAL "folder_back_edge")  # the folder model reaches up to the stages that write it
  file(APPEND ${WORK}/include/headmotion/experiment_dir.h "#include \"headmotion/pipeline.h\"\n")
  set(expect "core/include/headmotion/experiment_dir.h: includes headmotion/pipeline.h: experiment_dir -> pipeline is not a declared dependency")
elseif(PLANT STREQUAL "sweep_back_edge")  # the specs reach up to the alpha sweep
  file(APPEND ${WORK}/src/run_spec/run_spec.cpp "#include \"headmotion/alpha_sweep.h\"\n")
  set(expect "core/src/run_spec/run_spec.cpp: includes headmotion/alpha_sweep.h: run_spec -> alpha_sweep is not a declared dependency")
elseif(PLANT STREQUAL "app_header")      # core includes a header of app/
  file(APPEND ${WORK}/src/lag/lag.cpp "#include \"renderer.h\"\n")
  set(expect "core/src/lag/lag.cpp: includes \"renderer.h\", which is neither in its folder nor a core header")
elseif(PLANT STREQUAL "opengl")          # core includes OpenGL
  file(APPEND ${WORK}/src/plot/canvas.cpp "#include <GL/gl.h>\n")
  set(expect "core/src/plot/canvas.cpp: includes GL/gl.h: core knows nothing of OpenGL")
elseif(PLANT STREQUAL "unowned_header")  # a new header no module declares
  file(WRITE ${WORK}/include/headmotion/stray.h "#pragma once\n")
  set(expect "core/include/headmotion/stray.h: belongs to no module")
elseif(PLANT STREQUAL "cycle")           # the table itself runs back up: audio uses experiment
  file(APPEND ${table} "list(APPEND HM_audio_PRIVATE experiment)\n")
  set(expect "the modules form a cycle: audio -> experiment -> ")
else()
  message(FATAL_ERROR "unknown PLANT ${PLANT}")
endif()

run_step(rc out ${check_command})
expect_refused("planted ${PLANT}: the check" "${rc}" "${out}" "${expect}")
message(STATUS "planted ${PLANT}: refused as expected")
file(REMOVE_RECURSE ${WORK})
