# libdem: the simulator. Depends on libshape, never the reverse. One static library per
# folder of src/:
#   module      depends on              third-party
#   dem         shape contact           OpenMP, MPI (opt) the engine: world, contacts, broad
#                                                         phase, mesh walls, measure, stages,
#                                                         effects (no files, no scene format)
#   scene       dem library             toml++            scene TOML -> World + stages
#   checkpoint  dem                     -                 binary checkpoints of a run's state
#   demio       dem scene checkpoint    VTK (heavy)       a run's outputs: CSV series, VTK
#                                                         frames, progress, resume
#   render      demio shape             VTK rendering, X11 offscreen pictures of a run's frames
#                                       (heavy)           (grains render)
# So the engine, the scene reader and checkpoints build without PCL/CGAL/Ceres/Ipopt/VTK
# (GRAINS_WITH_HEAVY=OFF, the sanitizer build), and their tests run there.
include(${PROJECT_SOURCE_DIR}/cmake/GrainsModule.cmake)
# The effects register their scene keys from their own files and no code names them
# (grains/dem/effect.h): they are linked as objects (grains_dem_registered), never dropped.
grains_module(dem        DIR libdem DEPENDS shape contact PUBLIC_LIBS OpenMP::OpenMP_CXX
              SELF_REGISTERING effects triaxial)
# MPI when found (cmake/GrainsMPI.cmake): only comm.cpp names it; everything else reaches the
# other ranks through grains/dem/comm.h.
if(GRAINS_MPI_FOUND)
  target_link_libraries(grains_dem PRIVATE MPI::MPI_CXX)
  target_compile_definitions(grains_dem PRIVATE GRAINS_HAVE_MPI=1)
endif()
grains_module(scene      DIR libdem DEPENDS dem library PRIVATE_LIBS PkgConfig::TOMLPP)
grains_module(checkpoint DIR libdem DEPENDS dem)
if(GRAINS_WITH_HEAVY)
  grains_module(demio DIR libdem DEPENDS dem scene checkpoint
                PRIVATE_LIBS ${VTK_LIBRARIES} nlohmann_json::nlohmann_json)
  grains_module(render DIR libdem DEPENDS demio shape
                PRIVATE_LIBS VTK::RenderingCore VTK::RenderingOpenGL2 VTK::RenderingFreeType
                             VTK::RenderingAnnotation VTK::IOImage X11::X11)
endif()
