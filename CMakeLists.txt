cmake_minimum_required(VERSION 3.25)
project(roverloop VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ROVERLOOP_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(ROVERLOOP_TESTS "Build the tests" ON)
option(ROVERLOOP_BENCHMARKS "Build the benchmarks" ON)
option(ROVERLOOP_FUZZERS "Build the libFuzzer targets (Clang; everything with ASan + UBSan)" OFF)
if(ROVERLOOP_FUZZERS AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "ROVERLOOP_FUZZERS needs Clang's libFuzzer: configure with CXX=clang++")
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio video)
find_package(PNG REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# Debian's python3 (its NumPy, OpenCV and pytest), not another interpreter earlier on PATH
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development)
find_package(pybind11 2.6 CONFIG REQUIRED)
# static libraries that end up in the Python module are compiled position-independent
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# Options for every target of ours: warnings as errors, and no floating-point contraction
# (FMA changes Bullet trajectories within ~30 steps, docs/measured.md section 2), no -ffast-math.
function(roverloop_options target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror -ffp-contract=off)
  if(ROVERLOOP_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
  if(ROVERLOOP_FUZZERS)  # coverage for libFuzzer in every target; the sanitizers find the bugs
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                                             -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()

add_subdirectory(config)
add_subdirectory(nav)
add_subdirectory(sim)
add_subdirectory(tools)
if(NOT ROVERLOOP_SANITIZE AND NOT ROVERLOOP_FUZZERS)  # a Python module under ASan needs a
  add_subdirectory(python)                             # sanitized interpreter
endif()

if(ROVERLOOP_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ROVERLOOP_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
