# Surfel: surface modeling with oriented particles (Szeliski & Tonnesen 1992).
# SPDX-License-Identifier: GPL-3.0-or-later
cmake_minimum_required(VERSION 3.25)
project(Surfel VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_AUTOMOC ON)

option(SURFEL_BUILD_TESTS "Build the test suite" ON)
option(SURFEL_BUILD_BENCH "Build the benchmarks" ON)
option(SURFEL_WARNINGS_AS_ERRORS "Treat warnings as errors" OFF)
set(SURFEL_SANITIZER "" CACHE STRING "Sanitizers: empty, 'address,undefined' or 'thread'")
option(SURFEL_FUZZ "Build only the libFuzzer targets (needs clang)" OFF)

add_compile_options(-Wall -Wextra)
if(SURFEL_WARNINGS_AS_ERRORS)
  add_compile_options(-Werror)
endif()
if(SURFEL_SANITIZER)
  # -O1 and line tables (after the build type's flags, so they win): the level
  # the sanitizers document, and what their reports need. Measured on the two
  # heaviest files under ASan + UBSan, it compiles in 0.25 to 0.43 of the time
  # of -O2 -g (force_field.cpp 51 s against 207 s, fit.cpp 87 s against 200 s).
  add_compile_options(-fsanitize=${SURFEL_SANITIZER} -fno-omit-frame-pointer -O1 -g1)
  add_link_options(-fsanitize=${SURFEL_SANITIZER})
endif()

if(SURFEL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SURFEL_FUZZ needs clang (CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -g1)   # line tables: enough for reports
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
# OpenMP splits the force pass over the cores. libgomp is not built with TSan
# instrumentation, so thread-sanitizer builds use the serial path instead.
# The fuzzers run one input at a time on one thread, without OpenMP too.
if(NOT SURFEL_SANITIZER MATCHES "thread" AND NOT SURFEL_FUZZ)
  find_package(OpenMP REQUIRED)
endif()
find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets OpenGLWidgets Concurrent Test)
find_package(assimp 5 REQUIRED)

add_subdirectory(model)
if(SURFEL_FUZZ)
  add_subdirectory(tests/fuzz)
  return()
endif()
add_subdirectory(views)
add_subdirectory(tools)
add_subdirectory(app)
if(SURFEL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
