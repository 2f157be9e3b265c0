# Frame sources and output writers shared by the subcommands (OpenCV I/O, JSON).
add_library(roverloop_io STATIC
  frame_source.cc
  perception_log.cc
  synthetic.cc
  video_writer.cc)
add_library(roverloop::io ALIAS roverloop_io)
target_include_directories(roverloop_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(roverloop_io PUBLIC roverloop::nav opencv_imgcodecs opencv_videoio
                                          nlohmann_json::nlohmann_json)
roverloop_options(roverloop_io)

add_executable(roverloop roverloop.cc replay_cmd.cc world_cmd.cc render_cmd.cc scenario_io.cc
                         sequence_writer.cc)
target_link_libraries(roverloop PRIVATE roverloop::io roverloop::sim CLI11::CLI11)
set_target_properties(roverloop PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_compile_definitions(roverloop PRIVATE ROVERLOOP_VERSION="${PROJECT_VERSION}")
roverloop_options(roverloop)
