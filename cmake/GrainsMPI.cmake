# MPI (issue 28; docs/mpi.md): optional. With GRAINS_WITH_MPI=ON (the default) the build uses
# Open MPI when its development files are found (`make deps` installs libopenmpi-dev) and
# builds without it otherwise; OFF forces a build without. GRAINS_HAVE_MPI tells the code
# (the dem module's comm.cpp) which one it is; the engine calls the same Comm interface
# either way (grains/dem/comm.h).
option(GRAINS_WITH_MPI "Use MPI (Open MPI) for multi-process runs when it is found" ON)
set(GRAINS_MPI_FOUND OFF)
if(GRAINS_WITH_MPI)
  # PCL's config may already have looked for MPI's C part (through VTK::mpi); this adds C++.
  # Only the C API is used: no deprecated C++ bindings (libmpi_cxx, gone in Open MPI 5).
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
    set(GRAINS_MPI_FOUND ON)
  endif()
endif()
if(GRAINS_MPI_FOUND)
  execute_process(COMMAND ${MPIEXEC_EXECUTABLE} --version OUTPUT_VARIABLE mpiexec_version ERROR_QUIET TIMEOUT 10)
  string(REGEX MATCH "^[^\n]*" mpiexec_version "${mpiexec_version}")
  message(STATUS "grains: MPI used (MPI ${MPI_CXX_VERSION}, ${MPIEXEC_EXECUTABLE}: ${mpiexec_version})")
elseif(GRAINS_WITH_MPI)
  message(STATUS "grains: MPI not used (no MPI C++ development files or no mpirun found: "
                 "`make deps` installs libopenmpi-dev and openmpi-bin); runs are single-process")
else()
  message(STATUS "grains: MPI not used (GRAINS_WITH_MPI=OFF); runs are single-process")
endif()

# grains_mpi_test(NAME name NP n COMMAND cmd... [THREADS t] [ENVIRONMENT VAR=value...]
#                 [LABELS l...] [TIMEOUT s] [PASS_REGULAR_EXPRESSION re] [WILL_FAIL]
#                 [PROPERTIES prop value...])
# A ctest running `mpirun -np n cmd...`, registered only when MPI is used (label mpi; more
# test properties, e.g. FIXTURES_SETUP for a test that compares the run's outputs after,
# through PROPERTIES; a list-valued one with set_tests_properties after the call, inside
# if(GRAINS_MPI_FOUND)). The environment
# lets Open MPI start as root (CI and the dev machines run as root), oversubscribe the few
# cores CI has, and start quickly and reliably in a container without network: shared
# memory and loopback only (btl self,vader with the ob1 layer: probing UCX/OFI doubles the
# start-up), no single-copy (CMA needs ptrace rights containers often deny), ranks that
# yield when they wait (oversubscribed ranks that spin starve each other) and are bound to
# no core (mpirun binds rank k to core k: two tests side by side would share core 0, and a
# rank's OpenMP threads would share its one core). THREADS
# (default 1) is each rank's OMP_NUM_THREADS; ctest counts n*t processors for the test.
function(grains_mpi_test)
  cmake_parse_arguments(T "WILL_FAIL" "NAME;NP;THREADS;TIMEOUT;PASS_REGULAR_EXPRESSION"
                        "COMMAND;ENVIRONMENT;LABELS;PROPERTIES" ${ARGN})
  if(NOT GRAINS_MPI_FOUND)
    return()
  endif()
  if(NOT T_NAME OR NOT T_NP OR NOT T_COMMAND)
    message(FATAL_ERROR "grains_mpi_test: NAME, NP and COMMAND are required")
  endif()
  if(NOT T_THREADS)
    set(T_THREADS 1)
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  math(EXPR procs "${T_NP} * ${T_THREADS}")
  set(labels mpi ${T_LABELS})
  add_test(NAME ${T_NAME}
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${T_NP} ${MPIEXEC_PREFLAGS}
                   ${T_COMMAND} ${MPIEXEC_POSTFLAGS})
  set_tests_properties(${T_NAME} PROPERTIES
    PROCESSORS ${procs} TIMEOUT ${T_TIMEOUT} LABELS "${labels}"
    ENVIRONMENT "${GRAINS_MPI_TEST_ENV};OMP_NUM_THREADS=${T_THREADS};OMP_WAIT_POLICY=passive;${T_ENVIRONMENT}")
  if(T_PASS_REGULAR_EXPRESSION)
    set_tests_properties(${T_NAME} PROPERTIES PASS_REGULAR_EXPRESSION "${T_PASS_REGULAR_EXPRESSION}")
  endif()
  if(T_WILL_FAIL)
    set_tests_properties(${T_NAME} PROPERTIES WILL_FAIL ON)
  endif()
  if(T_PROPERTIES)
    set_tests_properties(${T_NAME} PROPERTIES ${T_PROPERTIES})
  endif()
endfunction()
set(GRAINS_MPI_TEST_ENV
    OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
    OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_mpi_yield_when_idle=1 OMPI_MCA_hwloc_base_binding_policy=none
    OMPI_MCA_btl=self,vader OMPI_MCA_pml=ob1 OMPI_MCA_btl_vader_single_copy_mechanism=none)
if(GRAINS_SANITIZE)
  # Open MPI's own allocations outlive MPI_Finalize: cmake/lsan_openmpi.supp names its
  # libraries, and full unwinding lets the stacks reach them.
  list(APPEND GRAINS_MPI_TEST_ENV ASAN_OPTIONS=fast_unwind_on_malloc=0
       LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_LIST_DIR}/lsan_openmpi.supp:print_suppressions=0)
endif()
