# libFuzzer targets over every reader of user files (`make fuzz`; clang only). Each runs the
# checks of tests/support/reader_fuzz.h, the same the seeded tests of tests/robust run in
# `make test`, so a property broken here is one broken there. The library and pairs readers
# are compiled in directly rather than through grains_library, which would pull in the fit
# and morphology modules (Ceres, Ipopt) that these readers never call.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "GRAINS_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++-14")
endif()
set(readers ${PROJECT_SOURCE_DIR}/libshape/src/library/library.cpp ${PROJECT_SOURCE_DIR}/libshape/src/library/pairs.cpp)
foreach(t scan library pairs)
  add_executable(fuzz_${t} fuzz_${t}.cpp ${readers})
  target_include_directories(fuzz_${t} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(fuzz_${t} PRIVATE grains_io grains_shape nlohmann_json::nlohmann_json grains_warnings)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
endforeach()
# The scene reader: the engine and its setup modules are light (no PCL/CGAL/Ceres/VTK).
add_executable(fuzz_scene fuzz_scene.cpp)
target_include_directories(fuzz_scene PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(fuzz_scene PRIVATE grains_scene grains_dem grains_dem_registered grains_library grains_contact grains_shape
                      nlohmann_json::nlohmann_json grains_warnings)
target_link_options(fuzz_scene PRIVATE -fsanitize=fuzzer)
