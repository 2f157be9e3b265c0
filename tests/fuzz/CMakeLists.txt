# libFuzzer targets (ROVERLOOP_FUZZERS=ON, built with Clang; .ci/fuzz runs them). Our libraries
# are built with coverage instrumentation and ASan + UBSan (the top-level CMakeLists.txt).
add_custom_target(fuzzers)

# roverloop_fuzzer(NAME SOURCES...): tests/fuzz/NAME.cc with the extra sources it needs
function(roverloop_fuzzer name)
  add_executable(${name} ${name}.cc ${ARGN})
  target_link_libraries(${name} PRIVATE roverloop::sim roverloop::io)
  target_compile_definitions(${name} PRIVATE ROVERLOOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  roverloop_options(${name})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzzers ${name})
endfunction()

set(tools ${PROJECT_SOURCE_DIR}/tools)
roverloop_fuzzer(fuzz_scenario ${tools}/scenario_io.cc)
roverloop_fuzzer(fuzz_sweep ${tools}/sweep.cc ${tools}/stats.cc ${tools}/scenario_io.cc)
roverloop_fuzzer(fuzz_frames)
roverloop_fuzzer(fuzz_episode_log ${tools}/sweep_records.cc ${tools}/sweep.cc ${tools}/stats.cc
                 ${tools}/scenario_io.cc)
