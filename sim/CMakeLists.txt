# The simulated world: Bullet physics, procedural terrain and rocks, assimp meshes.
find_package(Bullet REQUIRED)
find_package(assimp REQUIRED)
find_package(yaml-cpp REQUIRED)

add_library(roverloop_sim STATIC
  mesh.cc
  rock_field.cc
  rover.cc
  attitude_sensors.cc
  scenario_file.cc
  terrain.cc
  world.cc
  camera_model.cc
  sensor_model.cc
  render/context.cc
  render/gl.cc
  render/geometry.cc
  render/terrain_lod.cc
  render/rock_draw.cc
  render/bake_cache.cc
  render/sun_bake.cc
  render/passes.cc
  renderer.cc
  ground_truth.cc
  oracle.cc
  scorecard.cc
  episode.cc)
add_library(roverloop::sim ALIAS roverloop_sim)

# the renderer's GLSL shaders, edited as render/shaders/*.glsl and embedded into a generated
# header (sim/render/shader_sources.h) as raw string literals
file(GLOB ROVERLOOP_SHADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/render/shaders/*.glsl)
string(REPLACE ";" "|" ROVERLOOP_SHADER_ARG "${ROVERLOOP_SHADERS}")  # one command-line argument
set(ROVERLOOP_SHADER_HEADER ${PROJECT_BINARY_DIR}/generated/sim/render/shader_sources.h)
add_custom_command(
  OUTPUT ${ROVERLOOP_SHADER_HEADER}
  COMMAND ${CMAKE_COMMAND} -DOUT=${ROVERLOOP_SHADER_HEADER}
          -DNAMESPACE=roverloop::sim::render::shaders -DINPUTS=${ROVERLOOP_SHADER_ARG}
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_glsl.cmake
  DEPENDS ${ROVERLOOP_SHADERS} ${PROJECT_SOURCE_DIR}/cmake/embed_glsl.cmake
  COMMENT "Embedding the renderer's GLSL shaders" VERBATIM)
target_sources(roverloop_sim PRIVATE ${ROVERLOOP_SHADER_HEADER})
target_include_directories(roverloop_sim PRIVATE ${PROJECT_BINARY_DIR}/generated)
target_include_directories(roverloop_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(roverloop_sim SYSTEM PUBLIC ${BULLET_INCLUDE_DIRS})
find_library(OSMESA_LIBRARY OSMesa REQUIRED)
target_link_libraries(roverloop_sim PUBLIC ${BULLET_LIBRARIES} assimp::assimp yaml-cpp
                                           roverloop::config roverloop::nav opencv_core
                                           opencv_imgproc opencv_video Eigen3::Eigen
                                           ${OSMESA_LIBRARY})
# roverloop::config: the parameter machinery; roverloop::nav: the navigator, used by the
# closed-loop runner (episode.cc, scenario.h), whose parameters are part of a scenario
target_compile_definitions(roverloop_sim PRIVATE ROVERLOOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
roverloop_options(roverloop_sim)
