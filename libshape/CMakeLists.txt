# libshape: geometry, mass properties, contact geometry, scan IO, fitting, descriptors,
# particle libraries. One static library per folder of src/, so that the folders that
# include PCL/CGAL/Ceres/Ipopt are compiled and linked only where they are needed.
#
#   module       depends on                    third-party (private)
#   shape        -                             Eigen
#   contact      shape                         -
#   io           shape                         PCL, CGAL          (heavy)
#   morphology   shape io                      CGAL, nlohmann_json (heavy)
#   fit          shape io                      Ceres, Ipopt       (heavy)
#   library      shape                         nlohmann_json      (the file format and the
#                                                                  shape generators; light)
#   from_scan    shape io morphology fit library                  (heavy: scan -> particle)
#   volume       shape io morphology fit library from_scan  VTK, libtiff, zlib, OpenMP (heavy)
include(${PROJECT_SOURCE_DIR}/cmake/GrainsModule.cmake)

grains_module(shape    DIR libshape PUBLIC_LIBS Eigen3::Eigen)
grains_module(contact  DIR libshape DEPENDS shape)
# The library format reads fit reports as plain data (grains/fit/fit.h's structs): it needs
# the fit module's header, not its solvers.
grains_module(library  DIR libshape DEPENDS shape PUBLIC_LIBS nlohmann_json::nlohmann_json)
if(GRAINS_WITH_HEAVY)
  grains_module(io         DIR libshape DEPENDS shape
                PRIVATE_LIBS ${PCL_LIBRARIES} CGAL::CGAL
                PRIVATE_INCLUDES ${PCL_INCLUDE_DIRS})
  grains_module(morphology DIR libshape DEPENDS shape io PUBLIC_LIBS nlohmann_json::nlohmann_json PRIVATE_LIBS CGAL::CGAL)
  grains_module(fit        DIR libshape DEPENDS shape io PRIVATE_LIBS Ceres::ceres PkgConfig::IPOPT)
  grains_module(from_scan  DIR libshape DEPENDS shape io morphology fit library)
  grains_module(volume     DIR libshape DEPENDS shape io morphology fit library from_scan
                PRIVATE_LIBS ${VTK_LIBRARIES} TIFF::TIFF ZLIB::ZLIB OpenMP::OpenMP_CXX)
endif()
