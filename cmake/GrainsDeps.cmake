# All dependencies come from Debian 12 packages (see Makefile `deps`).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
find_package(GTest REQUIRED)

if(GRAINS_WITH_HEAVY)
  find_package(Ceres REQUIRED)
  pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
  find_package(CGAL REQUIRED COMPONENTS Core)
  find_package(PCL 1.12 REQUIRED COMPONENTS common io)
  # grains render (libdem/src/render) links these by target name; found first so that
  # VTK_LIBRARIES (demio's) stays the I/O set of the call below. Debian's VTK draws through
  # X11/GLX only, so the offscreen pictures need Xlib too (to find a display or start Xvfb).
  find_package(VTK REQUIRED COMPONENTS RenderingCore RenderingOpenGL2 RenderingFreeType
               RenderingAnnotation IOImage)
  find_package(X11 REQUIRED)
  # FiltersCore/FiltersGeneral: the labelled-volume module's surface extraction (flying edges).
  find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel IOXML IOLegacy FiltersCore FiltersGeneral)
  find_package(TIFF REQUIRED)
  find_package(ZLIB REQUIRED)
endif()

# Optional: MPI for multi-process runs (GRAINS_WITH_MPI, GRAINS_MPI_FOUND, grains_mpi_test()).
include(${CMAKE_CURRENT_LIST_DIR}/GrainsMPI.cmake)
