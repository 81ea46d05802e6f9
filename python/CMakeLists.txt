# The Python module `grains` (docs/python.md): a package folder build/python/grains holding
# __init__.py (pure-Python helpers) and the pybind11 extension _core. Built only when
# pybind11 and the Python headers are found, and only with the heavy parts (it binds fit,
# scan IO, libraries and libdem).
#
# The interpreter is Debian's /usr/bin/python3 unless Python3_EXECUTABLE is given: the
# `python3` first on PATH may be another installation without NumPy (pyenv), and the module
# must be built for the interpreter that runs the tests.
if(NOT GRAINS_WITH_HEAVY)
  return()
endif()
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the grains module is built for")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "grains Python module: skipped (needs python3-dev and pybind11-dev)")
  return()
endif()
message(STATUS "grains Python module: for ${Python3_EXECUTABLE} (${Python3_VERSION}), pybind11 ${pybind11_VERSION}")

set(pkg_dir ${CMAKE_BINARY_DIR}/python/grains)
file(GLOB py_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: no link-time optimisation (minutes of serial LTRANS per link on a shared machine).
pybind11_add_module(grains_python MODULE NO_EXTRAS ${py_srcs})
get_property(mods GLOBAL PROPERTY GRAINS_MODULES)
target_link_libraries(grains_python PRIVATE ${mods} nlohmann_json::nlohmann_json grains_warnings)
target_include_directories(grains_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
set_target_properties(grains_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${pkg_dir})
target_compile_definitions(grains_python PRIVATE GRAINS_VERSION="${PROJECT_VERSION}")

# The pure-Python part of the package, copied beside the extension (re-copied when it changes).
file(GLOB py_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/grains/*.py)
foreach(f IN LISTS py_files)
  get_filename_component(n ${f} NAME)
  configure_file(${f} ${pkg_dir}/${n} COPYONLY)
endforeach()

# cmake --install: into the interpreter's site folder below the prefix, as pip would put it
# (Debian: lib/python3.X/dist-packages, which Debian's python3 reads under /usr/local);
# overridable with GRAINS_PYTHON_INSTALL_DIR (relative to the prefix, or absolute).
if(NOT GRAINS_PYTHON_INSTALL_DIR)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c [=[
import sysconfig
s = "posix_local" if "posix_local" in sysconfig.get_scheme_names() else "posix_prefix"
p = sysconfig.get_path("platlib", s, vars={"base": "/P", "platbase": "/P"})
print(p.split("/P/", 1)[1].removeprefix("local/"))
]=]
                  OUTPUT_VARIABLE GRAINS_PYTHON_INSTALL_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()
install(TARGETS grains_python LIBRARY DESTINATION ${GRAINS_PYTHON_INSTALL_DIR}/grains)
install(FILES ${py_files} DESTINATION ${GRAINS_PYTHON_INSTALL_DIR}/grains)

# pytest, run by ctest (so `make test` runs it) with the build tree's module and program.
if(GRAINS_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy, pytest" RESULT_VARIABLE py_test_deps
                  OUTPUT_QUIET ERROR_QUIET)
  if(NOT py_test_deps EQUAL 0)
    message(STATUS "grains Python tests: skipped (${Python3_EXECUTABLE} lacks numpy or pytest)")
  else()
    # -p no:cacheprovider: nothing written into the source tree. The test folder is named
    # explicitly, so pytest's exit 5 (nothing collected) would be a failure, never a pass.
    add_test(NAME python COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                                 ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    set_tests_properties(python PROPERTIES LABELS python TIMEOUT 300
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;GRAINS_CLI=$<TARGET_FILE:grains>;GRAINS_SOURCE_DIR=${PROJECT_SOURCE_DIR};OMP_NUM_THREADS=2")
  endif()
endif()
