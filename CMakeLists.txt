cmake_minimum_required(VERSION 3.25)
# C is enabled on purpose: PCL 1.13's CMake config pulls VTK::mpi, whose MPI::MPI_C target
# only exists when the C language is on.
project(grains VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Use ccache when the machine has it (not a dependency): the PCL/CGAL/Ceres units are
# expensive and are rebuilt often in parallel checkouts.
find_program(GRAINS_CCACHE ccache)
if(GRAINS_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${GRAINS_CCACHE})
endif()

option(GRAINS_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(GRAINS_TSAN "Build with ThreadSanitizer" OFF)
option(GRAINS_WITH_HEAVY "Build the parts that need PCL/CGAL/Ceres/Ipopt/VTK (scan IO, fitting, output)" ON)
option(GRAINS_FUZZ "Build the libFuzzer targets of fuzz/ (clang; `make fuzz`)" OFF)

include(cmake/GrainsWarnings.cmake)
include(cmake/GrainsDeps.cmake)

add_subdirectory(libshape)
add_subdirectory(libdem)
add_subdirectory(tools)

# Our own switch: a dependency's CMake config (VTK/PCL) leaves BUILD_TESTING=OFF in the cache.
option(GRAINS_BUILD_TESTS "Build the GoogleTest suite" ON)
if(GRAINS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# The Python module (docs/python.md), when pybind11 and the Python headers are found; after
# enable_testing(), which its pytest run needs.
add_subdirectory(python)
add_subdirectory(bench)
if(GRAINS_FUZZ)
  add_subdirectory(fuzz)
endif()
