find_package(GTest REQUIRED)
include(GoogleTest)

# `unit_tests` builds only the unit-labelled binaries (the sanitizer build needs no more)
add_custom_target(unit_tests)

# roverloop_test(NAME SOURCES... LIBS ...): one GoogleTest binary, registered with CTest.
# LABEL unit (fast, run under the sanitizers too) or scenario (end to end).
function(roverloop_test name)
  cmake_parse_arguments(T "" "LABEL" "SOURCES;LIBS" ${ARGN})
  if(NOT T_LABEL)
    set(T_LABEL unit)
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE ROVERLOOP_BINARY="$<TARGET_FILE:roverloop>"
                                             ROVERLOOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  roverloop_options(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "DISPLAY=" LABELS ${T_LABEL})
  if(T_LABEL STREQUAL "unit")
    add_dependencies(unit_tests ${name})
  endif()
endfunction()

roverloop_test(nav_stages_test SOURCES nav/corner_detector_test.cc nav/clusterer_test.cc
               nav/pyramid_lk_test.cc nav/foe_test.cc LIBS roverloop::io)
roverloop_test(navigator_test SOURCES nav/navigator_test.cc nav/ground_test.cc LIBS roverloop::io)
roverloop_test(stats_test SOURCES tools/stats_test.cc ${PROJECT_SOURCE_DIR}/tools/stats.cc
               LIBS roverloop::io)
roverloop_test(sim_test SOURCES sim/world_test.cc sim/rock_field_test.cc sim/scenario_file_test.cc
               sim/attitude_sensors_test.cc
               LIBS roverloop::sim)
roverloop_test(camera_model_test SOURCES sim/camera_model_test.cc sim/sensor_model_test.cc
               LIBS roverloop::sim)
roverloop_test(renderer_test SOURCES sim/renderer_test.cc sim/camera_band_limit_test.cc
               sim/bake_cache_test.cc
               sim/scorecard_test.cc LIBS roverloop::sim)
roverloop_test(episode_test SOURCES sim/episode_test.cc LIBS roverloop::sim LABEL scenario)
roverloop_test(replay_cli_test SOURCES tools/replay_cli_test.cc
               LIBS roverloop::io opencv_imgcodecs LABEL cli)
roverloop_test(world_cli_test SOURCES tools/world_cli_test.cc LIBS roverloop::sim LABEL cli)
roverloop_test(run_cli_test SOURCES tools/run_cli_test.cc
               LIBS roverloop::io opencv_imgcodecs opencv_videoio LABEL cli)
add_dependencies(run_cli_test roverloop)
roverloop_test(record_cli_test SOURCES tools/record_cli_test.cc
               LIBS roverloop::io opencv_video opencv_imgcodecs Eigen3::Eigen LABEL cli)
add_dependencies(record_cli_test roverloop)
roverloop_test(sweep_test SOURCES tools/sweep_test.cc ${PROJECT_SOURCE_DIR}/tools/sweep.cc
               ${PROJECT_SOURCE_DIR}/tools/stats.cc
               ${PROJECT_SOURCE_DIR}/tools/scenario_io.cc LIBS roverloop::sim roverloop::io
               LABEL scenario)
roverloop_test(sweep_records_test SOURCES tools/sweep_records_test.cc
               ${PROJECT_SOURCE_DIR}/tools/sweep_records.cc ${PROJECT_SOURCE_DIR}/tools/sweep.cc
               ${PROJECT_SOURCE_DIR}/tools/stats.cc
               ${PROJECT_SOURCE_DIR}/tools/scenario_io.cc LIBS roverloop::sim roverloop::io)
add_dependencies(sweep_test roverloop)
add_dependencies(replay_cli_test roverloop)
roverloop_test(output_file_test SOURCES tools/output_file_test.cc LIBS roverloop::io)
roverloop_test(png_encoder_test SOURCES tools/png_encoder_test.cc LIBS roverloop::io opencv_imgcodecs)
roverloop_test(sequence_writer_test SOURCES tools/sequence_writer_test.cc
               ${PROJECT_SOURCE_DIR}/tools/sequence_writer.cc LIBS roverloop::io roverloop::sim
               opencv_imgcodecs)
roverloop_test(bad_input_cli_test SOURCES tools/bad_input_cli_test.cc
               LIBS roverloop::io opencv_imgcodecs LABEL cli)
add_dependencies(bad_input_cli_test roverloop)
roverloop_test(output_status_cli_test SOURCES tools/output_status_cli_test.cc
               LIBS roverloop::io opencv_imgcodecs opencv_videoio LABEL cli)
add_dependencies(output_status_cli_test roverloop)

# the regression suite: every scenario with an expect: outcome, in parallel child processes
add_test(NAME regress_suite
         COMMAND roverloop regress ${PROJECT_SOURCE_DIR}/scenarios --out ${CMAKE_BINARY_DIR}/regress
                 --junit ${CMAKE_BINARY_DIR}/regress/junit.xml
                 --baseline ${PROJECT_SOURCE_DIR}/scenarios/baseline.json
                 --report ${CMAKE_BINARY_DIR}/regress/report)
set_tests_properties(regress_suite PROPERTIES LABELS scenario ENVIRONMENT "DISPLAY="
                     TIMEOUT 1800 RUN_SERIAL TRUE)
add_dependencies(world_cli_test roverloop)

if(ROVERLOOP_BENCHMARKS)
  find_package(benchmark REQUIRED)
  # bench_<name>: Google Benchmark executables in the build root
  function(roverloop_bench name)
    add_executable(bench_${name} bench/bench_${name}.cc)
    target_link_libraries(bench_${name} PRIVATE ${ARGN} benchmark::benchmark)
    target_compile_definitions(bench_${name} PRIVATE ROVERLOOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    set_target_properties(bench_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
    roverloop_options(bench_${name})
  endfunction()
  roverloop_bench(nav roverloop::io)
  roverloop_bench(physics roverloop::sim)
  roverloop_bench(render roverloop::sim)
endif()

# the Slurm recipe for real: single-node Slurm on localhost, a job array of shards, a merge
# (skipped, with the reason, when Slurm cannot start here)
add_test(NAME slurm_sweep
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_sweep_test.sh $<TARGET_FILE:roverloop>
                 ${CMAKE_CURRENT_SOURCE_DIR}/slurm/tiny_sweep.yaml)
set_tests_properties(slurm_sweep PROPERTIES LABELS scenario SKIP_RETURN_CODE 77 RUN_SERIAL TRUE
                     TIMEOUT 1200 ENVIRONMENT "DISPLAY=")

# the README's Python example reads a recorded sequence (OpenCV and NumPy from Debian)
find_program(SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(SYSTEM_PYTHON3)
  add_test(NAME python_example
           COMMAND bash -c "$<TARGET_FILE:roverloop> record ${PROJECT_SOURCE_DIR}/scenarios/rock_ahead.yaml --frames 3 --no-video --out ${CMAKE_BINARY_DIR}/python_example > /dev/null && ${SYSTEM_PYTHON3} ${PROJECT_SOURCE_DIR}/examples/load_sequence.py ${CMAKE_BINARY_DIR}/python_example 2")
  set_tests_properties(python_example PROPERTIES LABELS cli ENVIRONMENT "DISPLAY="
                       PASS_REGULAR_EXPRESSION "rocks in view 1 ")
  # the documentation (pytest): the generated reference pages are current; the runnable blocks of
  # the README and docs/ run; every option they show exists
  # PYTHONPATH: `import roverloop` in a block takes this build's module
  set(docs_env "ROVERLOOP_BINARY=$<TARGET_FILE:roverloop>;ROVERLOOP_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
               "PYTHONPATH=${CMAKE_BINARY_DIR}/python")
  add_test(NAME docs_reference_current
           COMMAND ${SYSTEM_PYTHON3} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/docs/test_docs.py -k "reference or marks or options")
  add_test(NAME docs_runnable_blocks
           COMMAND ${SYSTEM_PYTHON3} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/docs/test_docs.py -k runnable_blocks
                   --basetemp=${CMAKE_BINARY_DIR}/docs_blocks)
  set_tests_properties(docs_reference_current PROPERTIES LABELS cli ENVIRONMENT "${docs_env}")
  set_tests_properties(docs_runnable_blocks PROPERTIES LABELS cli ENVIRONMENT "${docs_env}"
                       TIMEOUT 1800)
  # examples/attribute_collisions.py on sweep folders the test writes
  add_test(NAME attribute_collisions
           COMMAND ${SYSTEM_PYTHON3} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/python/test_attribute_collisions.py)
  set_tests_properties(attribute_collisions PROPERTIES LABELS cli)
  # examples/attribute_false_alarms.py likewise
  add_test(NAME attribute_false_alarms
           COMMAND ${SYSTEM_PYTHON3} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/python/test_attribute_false_alarms.py)
  set_tests_properties(attribute_false_alarms PROPERTIES LABELS cli)
endif()
if(SYSTEM_PYTHON3 AND TARGET roverloop_python)
  # the Python API (pytest): a Python loop equals `roverloop run`, observations, errors, ground
  # truth against `record`'s files, a Python driver through `sweep`
  add_test(NAME python_api
           COMMAND ${SYSTEM_PYTHON3} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/python/test_api.py
                   --basetemp=${CMAKE_BINARY_DIR}/python_api)
  set_tests_properties(python_api PROPERTIES LABELS cli ENVIRONMENT "${docs_env};DISPLAY="
                       TIMEOUT 900)
endif()
