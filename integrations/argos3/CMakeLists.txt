# The project's learners and worlds inside ARGoS3 (the thesis's simulator), built against an install:
#   cmake -S integrations/argos3 -B build -DARGOS3_PREFIX=/path/to/argos3 && cmake --build build
# `baldwin argos run` does this for you (docs/argos.md).
cmake_minimum_required(VERSION 3.16)
project(baldwin_argos3 CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# no fused multiply-adds: the learner's arithmetic stays the Python reference's, operation by operation
add_compile_options(-ffp-contract=off -Wall)

set(ARGOS3_PREFIX "" CACHE PATH "ARGoS3 install prefix (holds share/argos3/cmake)")
list(APPEND CMAKE_PREFIX_PATH "${ARGOS3_PREFIX}")  # its headers and libraries
set(ARGOS_CMAKE_DIR "${ARGOS3_PREFIX}/share/argos3/cmake" CACHE PATH "ARGoS3's CMake modules")
find_package(ARGoS REQUIRED CONFIG PATHS "${ARGOS3_PREFIX}/share/argos3/cmake" NO_DEFAULT_PATH)
include_directories(${CMAKE_SOURCE_DIR} ${ARGOS_INCLUDE_DIRS})
link_directories(${ARGOS_LIBRARY_DIR})

add_library(baldwin_argos3 MODULE
  controllers/learner_controller.cpp
  controllers/target_controller.cpp
  loop_functions/world_loop_functions.cpp)
target_link_libraries(baldwin_argos3
  argos3core_simulator argos3plugin_simulator_footbot argos3plugin_simulator_genericrobot
  argos3plugin_simulator_entities)
