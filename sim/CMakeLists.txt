# The simulated world: Bullet physics, procedural terrain and rocks, assimp meshes.
find_package(Bullet REQUIRED)
find_package(assimp REQUIRED)
find_package(yaml-cpp REQUIRED)

add_library(roverloop_sim STATIC
  mesh.cc
  rock_field.cc
  rover.cc
  scenario_file.cc
  terrain.cc
  world.cc
  renderer.cc
  ground_truth.cc
  scorecard.cc
  episode.cc)
add_library(roverloop::sim ALIAS roverloop_sim)
target_include_directories(roverloop_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(roverloop_sim SYSTEM PUBLIC ${BULLET_INCLUDE_DIRS})
find_library(OSMESA_LIBRARY OSMesa REQUIRED)
target_link_libraries(roverloop_sim PUBLIC ${BULLET_LIBRARIES} assimp::assimp yaml-cpp
                                           roverloop::nav opencv_core opencv_imgproc opencv_video Eigen3::Eigen ${OSMESA_LIBRARY})
# roverloop::nav: its field lists are the parameter mechanism; the navigator itself is used only
# by the closed-loop runner (episode.cc, scenario.h)
target_compile_definitions(roverloop_sim PRIVATE ROVERLOOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
roverloop_options(roverloop_sim)
