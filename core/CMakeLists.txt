# The core: no OpenGL, no windows. One library per module (core/src/<module>/ and its headers in
# core/include/headmotion/), each compiled against its own headers and those of the modules it
# declares, nothing else (core/cmake/layers.cmake says how); docs/architecture.md draws the graph.
# A new module is one line here. USES: modules its headers include; PRIVATE: modules only its
# sources include. Each line sits below the modules it uses; the configure-time check refuses a
# cycle, an undeclared include, a header or folder of no module, and OpenGL.
set(HEADMOTION_LAYER_SRC ${CMAKE_CURRENT_SOURCE_DIR}/src)
set(HEADMOTION_LAYER_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include)
set(HEADMOTION_LAYER_COMMON_LIBS Eigen3::Eigen OpenMP::OpenMP_CXX Threads::Threads)
include(cmake/layers.cmake)

#                 module       its headers                                    uses (public)                     private
headmotion_module(io           HEADERS error.h table.h npz.h                                                      LIBS ZLIB::ZLIB)
headmotion_module(seed         HEADERS seed.h)
headmotion_module(frame_mask   HEADERS frame_mask.h)
headmotion_module(frame_rate   HEADERS frame_rate.h)
headmotion_module(result_rows  HEADERS result_rows.h)
headmotion_module(systems      HEADERS systems.h)
headmotion_module(audio        HEADERS audio.h                                                                  PRIVATE io LIBS PkgConfig::SNDFILE PkgConfig::SAMPLERATE)
headmotion_module(features     HEADERS features.h vad.h                       USES audio frame_rate                       PRIVATE io)
headmotion_module(nn           HEADERS nn.h model_file.h                                                        PRIVATE io seed)
headmotion_module(lag          HEADERS lag.h                                  USES audio                        PRIVATE features io seed)
headmotion_module(cca          HEADERS cca.h cca_context.h                    USES lag nn                       PRIVATE io)
headmotion_module(metrics      HEADERS metrics.h pooled.h                     USES frame_mask frame_rate                  PRIVATE cca io seed)
headmotion_module(field_metrics HEADERS field_metrics.h                   USES audio frame_mask frame_rate metrics PRIVATE io seed)
headmotion_module(plot         HEADERS plot.h                                                                   PRIVATE systems io LIBS PkgConfig::CAIRO)
headmotion_module(motion       HEADERS motion.h bvh.h markers.h motion_csv.h rotation.h USES frame_mask frame_rate        PRIVATE io)
headmotion_module(motion_strength HEADERS motion_strength.h                  USES motion                       PRIVATE io)
headmotion_module(export       HEADERS export.h                               USES motion                       PRIVATE io)
headmotion_module(synth        HEADERS synth.h                                                                  PRIVATE audio motion io seed frame_rate LIBS PkgConfig::SNDFILE PkgConfig::SAMPLERATE)
headmotion_module(config       HEADERS config.h                               USES features metrics nn          PRIVATE io)
headmotion_module(models       HEADERS models.h                               USES config features frame_mask metrics nn PRIVATE cca systems io seed)
headmotion_module(report       HEADERS report.h                               USES config lag metrics plot result_rows PRIVATE systems io)
headmotion_module(run_spec     HEADERS run_spec.h                             USES config                       PRIVATE io)
headmotion_module(corpus       HEADERS corpus.h                               USES run_spec                     PRIVATE audio motion io)
headmotion_module(experiment_dir HEADERS experiment_dir.h                     USES config motion result_rows run_spec PRIVATE systems io frame_rate)
headmotion_module(pipeline     HEADERS pipeline.h                             USES audio config experiment_dir lag metrics models motion report run_spec PRIVATE features systems io seed)
headmotion_module(experiment   HEADERS experiment.h                           USES report run_spec              PRIVATE pipeline cca lag io)
headmotion_module(external_system HEADERS external_system.h                  USES experiment_dir frame_rate motion PRIVATE systems io)
headmotion_module(evaluation   HEADERS evaluation.h                           USES external_system field_metrics metrics report PRIVATE audio experiment_dir motion pipeline plot systems io)
headmotion_module(alpha_sweep  HEADERS alpha_sweep.h                          USES config experiment_dir metrics models pipeline report PRIVATE audio features plot systems io seed)
headmotion_module(mushra       HEADERS mushra.h                               USES experiment_dir external_system motion        PRIVATE plot systems io seed frame_rate)
headmotion_module(streaming    HEADERS streaming.h                            USES audio features models        PRIVATE io systems LIBS PkgConfig::SAMPLERATE)

# The build's paths (build_paths.h, generated by the top CMakeLists.txt): io's sources only.
target_include_directories(headmotion_io PRIVATE ${CMAKE_BINARY_DIR}/generated)

# headmotion_core: every module, for app/, tests/, fuzzers and benchmarks.
headmotion_finish_modules(headmotion_core)
target_include_directories(headmotion_core INTERFACE ${CMAKE_BINARY_DIR}/generated)
target_compile_definitions(headmotion_core INTERFACE HEADMOTION_VERSION="${PROJECT_VERSION}")

if(HEADMOTION_TESTS)
  add_subdirectory(${CMAKE_SOURCE_DIR}/tests/layers ${CMAKE_BINARY_DIR}/tests/layers)
endif()
