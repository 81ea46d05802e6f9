# The `grains` program: tools/grains.cpp plus one file per subcommand (cmd_*.cpp), each of
# which registers itself (see commands.h), so adding a subcommand touches no shared file.
if(GRAINS_WITH_HEAVY)
  file(GLOB tool_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  add_executable(grains ${tool_srcs})
  get_property(mods GLOBAL PROPERTY GRAINS_MODULES)
  target_link_libraries(grains PRIVATE ${mods} CLI11::CLI11 nlohmann_json::nlohmann_json grains_warnings)
  target_compile_definitions(grains PRIVATE GRAINS_VERSION="${PROJECT_VERSION}")
  target_include_directories(grains PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endif()
