# OpenCV's image decoders and video I/O, loaded by roverloop_io at their first use (media.h):
# linked, their ~210 shared libraries would cost every process ~0.2 s at its start.
add_library(roverloop_media MODULE media_module.cc)
target_include_directories(roverloop_media PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(roverloop_media PRIVATE opencv_core opencv_imgcodecs opencv_videoio)
set_target_properties(roverloop_media PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
roverloop_options(roverloop_media)

# Frame sources and output writers shared by the subcommands (PNG, JSON, the media module).
add_library(roverloop_io STATIC
  frame_source.cc
  media.cc
  output_file.cc
  png_encoder.cc
  run_status.cc
  perception_log.cc
  synthetic.cc
  video_writer.cc)
add_library(roverloop::io ALIAS roverloop_io)
target_include_directories(roverloop_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(roverloop_io PUBLIC roverloop::nav PNG::PNG nlohmann_json::nlohmann_json
                                   PRIVATE ${CMAKE_DL_LIBS})
target_compile_definitions(roverloop_io PRIVATE
                           ROVERLOOP_MEDIA_MODULE="$<TARGET_FILE:roverloop_media>")
add_dependencies(roverloop_io roverloop_media)  # whatever links the library can load it
roverloop_options(roverloop_io)

# An episode's files and the scenario loader as the commands and the Python module share them.
add_library(roverloop_episode_io STATIC episode_io.cc scenario_io.cc)
add_library(roverloop::episode_io ALIAS roverloop_episode_io)
target_link_libraries(roverloop_episode_io PUBLIC roverloop::io roverloop::sim)
roverloop_options(roverloop_episode_io)

# drive.mode = python: the policy runs in an interpreter embedded in the command.
add_library(roverloop_python_policy STATIC python_policy.cc)
target_link_libraries(roverloop_python_policy PUBLIC roverloop::sim pybind11::embed)
set_target_properties(roverloop_python_policy PROPERTIES CXX_VISIBILITY_PRESET hidden)
target_compile_definitions(roverloop_python_policy PRIVATE ROVERLOOP_PYTHON="${Python3_EXECUTABLE}")
roverloop_options(roverloop_python_policy)

add_executable(roverloop roverloop.cc replay_cmd.cc world_cmd.cc render_cmd.cc
                         sequence_writer.cc run_cmd.cc map_view.cc
                         regress_cmd.cc regress_baseline.cc regress_report.cc subprocess.cc episode_runner.cc stats.cc record_cmd.cc sweep.cc
                         sweep_cmd.cc sweep_records.cc docs_cmd.cc)
target_link_libraries(roverloop PRIVATE roverloop::episode_io roverloop_python_policy
                                        CLI11::CLI11)
set_target_properties(roverloop PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# the commit the build was configured from, for provenance in summary.json and meta.json
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE ROVERLOOP_GIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT ROVERLOOP_GIT)
  set(ROVERLOOP_GIT unknown)
endif()
target_compile_definitions(roverloop PRIVATE ROVERLOOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             ROVERLOOP_VERSION="${PROJECT_VERSION}")
target_compile_definitions(roverloop_episode_io PRIVATE ROVERLOOP_VERSION="${PROJECT_VERSION}"
                                                        ROVERLOOP_GIT="${ROVERLOOP_GIT}")
roverloop_options(roverloop)
