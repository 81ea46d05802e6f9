# Benchmarks: one executable per bench/*.cpp, not built by default (`make bench` builds and
# runs them). They print what they measured and write CSV + PNG under bench/results/ (bench/results/README.md).
get_property(mods GLOBAL PROPERTY GRAINS_MODULES)
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_custom_target(benchmarks)
foreach(src IN LISTS bench_srcs)
  get_filename_component(name ${src} NAME_WE)
  add_executable(bench_${name} EXCLUDE_FROM_ALL ${src})
  target_link_libraries(bench_${name} PRIVATE ${mods} grains_warnings)
  target_include_directories(bench_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(bench_${name} PRIVATE
    GRAINS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GRAINS_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  add_dependencies(benchmarks bench_${name})
endforeach()
