# libdem: the simulator. Depends on libshape, never the reverse.
#   module   depends on                      third-party
#   dem      shape contact library           OpenMP, toml++, VTK (output), nlohmann_json
include(${PROJECT_SOURCE_DIR}/cmake/GrainsModule.cmake)
if(GRAINS_WITH_HEAVY)
  grains_module(dem DIR libdem DEPENDS shape contact library
                PUBLIC_LIBS OpenMP::OpenMP_CXX
                PRIVATE_LIBS PkgConfig::TOMLPP ${VTK_LIBRARIES} nlohmann_json::nlohmann_json)
endif()
