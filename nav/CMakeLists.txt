# The navigation core: OpenCV (core, imgproc), Eigen and the header-only parameter machinery
# (roverloop::config) only, so it runs on a real rover unchanged.
add_library(roverloop_nav STATIC
  corner_detector.cc
  clusterer.cc
  pyramid_lk.cc
  foe.cc
  ttc.cc
  ground.cc
  behaviours.cc
  navigator.cc
  overlay.cc)
add_library(roverloop::nav ALIAS roverloop_nav)
target_include_directories(roverloop_nav PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(roverloop_nav PUBLIC roverloop::config opencv_core opencv_imgproc Eigen3::Eigen)
roverloop_options(roverloop_nav)
