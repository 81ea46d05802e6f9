# The real scans and reference data (CI has them beside the checkout); a worktree elsewhere
# points here with -DGRAINS_SHARED_DIR=...
set(GRAINS_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "folder holding data/scans and reference")
# One GoogleTest executable per folder (tests/shape -> test_shape, ...). tests/support holds
# shared helpers (random shapes and poses, matchers). Folders whose module needs the heavy
# dependencies are skipped when GRAINS_WITH_HEAVY is OFF (the sanitizer build): the
# geometry, and the DEM engine with its scene reader and checkpoints (tests/dem), which need
# none of them; their outputs (VTK) are tested in tests/demio. tests/mpi (grains/dem/comm.h
# over several ranks, its own main) is built only when MPI is (cmake/GrainsMPI.cmake), and
# also run under mpirun below.
include(GoogleTest)
get_property(mods GLOBAL PROPERTY GRAINS_MODULES)
set(light_dirs shape contact dem mpi)

file(GLOB support_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(grains_test_support STATIC ${support_srcs} ${CMAKE_CURRENT_SOURCE_DIR}/support/empty.cpp)
target_include_directories(grains_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(grains_test_support PUBLIC grains_shape GTest::gtest)

file(GLOB test_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS test_dirs)
  if(NOT IS_DIRECTORY ${dir})
    continue()
  endif()
  get_filename_component(name ${dir} NAME)
  if(name STREQUAL "support" OR name STREQUAL "data")
    continue()
  endif()
  if(NOT GRAINS_WITH_HEAVY AND NOT name IN_LIST light_dirs)
    continue()
  endif()
  if(name STREQUAL "mpi" AND NOT GRAINS_MPI_FOUND)
    continue()
  endif()
  file(GLOB srcs CONFIGURE_DEPENDS ${dir}/*.cpp)
  if(NOT srcs)
    continue()
  endif()
  add_executable(test_${name} ${srcs})
  # tests/mpi has its own main (GoogleTest on every rank).
  if(name STREQUAL "mpi")
    set(gtest_lib GTest::gtest)
  else()
    set(gtest_lib GTest::gtest_main)
  endif()
  target_link_libraries(test_${name} PRIVATE ${mods} grains_test_support ${gtest_lib} grains_warnings)
  if(name STREQUAL "dem")
    # libdem's internal helpers (src/dem/*.h) have unit tests of their own.
    target_include_directories(test_dem PRIVATE ${PROJECT_SOURCE_DIR}/libdem/src)
  endif()
  target_compile_definitions(test_${name} PRIVATE
    GRAINS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GRAINS_SHARED_DIR="${GRAINS_SHARED_DIR}"
    GRAINS_BINARY_DIR="${CMAKE_BINARY_DIR}")
  # Test discovery at run time keeps the configure step cheap; a per-test timeout catches hangs.
  gtest_discover_tests(test_${name} DISCOVERY_MODE PRE_TEST PROPERTIES TIMEOUT 600 LABELS ${name}
                       # ctest runs tests side by side on few cores: spinning OpenMP workers
                       # (libgomp's default) then steal the cores the other tests need.
                       ENVIRONMENT OMP_WAIT_POLICY=passive)
endforeach()

# The communicator over 1, 2 and 3 ranks (each test on every rank; a failure on any fails the
# run), and what `grains` does under mpirun: a serial command refuses (exit 2, one line), the
# program starts and ends cleanly at 2 ranks after its OMP_WAIT_POLICY re-exec (the variable
# unset, so the re-exec happens under mpirun).
if(TARGET test_mpi)
  foreach(np 1 2 3)
    grains_mpi_test(NAME mpi_comm_np${np} NP ${np} COMMAND $<TARGET_FILE:test_mpi> TIMEOUT 60)
  endforeach()
endif()
if(TARGET grains AND GRAINS_MPI_FOUND)
  grains_mpi_test(NAME mpi_grains_serial_refused NP 2 COMMAND $<TARGET_FILE:grains> props x.ply TIMEOUT 60
                  PASS_REGULAR_EXPRESSION "grains props: a serial command, started as one of 2 MPI ranks")
  grains_mpi_test(NAME mpi_grains_starts NP 2 COMMAND $<TARGET_FILE:grains> --version TIMEOUT 60
                  PASS_REGULAR_EXPRESSION "grains [0-9.]+[^\n]*\n[^\n]*grains [0-9.]+")
  set_tests_properties(mpi_grains_starts PROPERTIES ENVIRONMENT_MODIFICATION "OMP_WAIT_POLICY=unset:;GOMP_SPINCOUNT=unset:")
  # grains run on 1, 2 and 3 ranks: every output file byte for byte, and a run interrupted at
  # 3 ranks resumed at 2 (tests/mpi/runs_agree.sh). A short servo triaxial (plane walls), and
  # the turning drum (a mesh wall) with VTK frames.
  set(agree ${CMAKE_CURRENT_SOURCE_DIR}/mpi/runs_agree.sh)
  set(scenes ${PROJECT_SOURCE_DIR}/data/scenes)
  add_test(NAME mpi_run_triaxial_agrees
           COMMAND bash ${agree} $<TARGET_FILE:grains> ${CMAKE_BINARY_DIR}/test_output/mpi/triaxial
                   ${scenes}/triaxial_poly_reduced.toml --set particles[0].count=150 --set stages[0].stop.steps=1000
                   --set stages[1].stop.steps=1500 --set stages[2].stop.steps=1500)
  add_test(NAME mpi_run_drum_agrees
           COMMAND bash ${agree} $<TARGET_FILE:grains> ${CMAKE_BINARY_DIR}/test_output/mpi/drum ${scenes}/drum_stl.toml
                   --set particles[0].count=60 --set particles[1].count=30 --set stages[0].stop.steps=3000
                   --set output.vtk_every=500)
  set_tests_properties(mpi_run_triaxial_agrees mpi_run_drum_agrees PROPERTIES
    LABELS mpi PROCESSORS 2 TIMEOUT 300
    ENVIRONMENT "${GRAINS_MPI_TEST_ENV};MPIEXEC=${MPIEXEC_EXECUTABLE};OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive")
endif()
