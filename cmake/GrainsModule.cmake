# grains_module(NAME DIR <libshape|libdem> [DEPENDS m...] [PUBLIC_LIBS ...] [PRIVATE_LIBS ...]
#               [PRIVATE_INCLUDES ...])
# Builds the static library grains_NAME from DIR/src/NAME/*.cpp with public headers in
# DIR/include (included as <grains/NAME/...>). A module with no sources yet is an interface
# target, so folders can be filled in one at a time.
include_guard(GLOBAL)
set_property(GLOBAL PROPERTY GRAINS_MODULES "")

function(grains_module name)
  cmake_parse_arguments(M "" "DIR" "DEPENDS;PUBLIC_LIBS;PRIVATE_LIBS;PRIVATE_INCLUDES" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${M_DIR}/src/${name}/*.cpp)
  set(deps "")
  foreach(d IN LISTS M_DEPENDS)
    list(APPEND deps grains_${d})
  endforeach()
  if(srcs)
    add_library(grains_${name} STATIC ${srcs})
    target_include_directories(grains_${name} PUBLIC ${PROJECT_SOURCE_DIR}/${M_DIR}/include
                                              PRIVATE ${PROJECT_SOURCE_DIR}/${M_DIR}/src)
    target_link_libraries(grains_${name} PUBLIC ${deps} ${M_PUBLIC_LIBS} PRIVATE grains_warnings ${M_PRIVATE_LIBS})
    if(M_PRIVATE_INCLUDES)
      target_include_directories(grains_${name} SYSTEM PRIVATE ${M_PRIVATE_INCLUDES})
    endif()
    set_target_properties(grains_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  else()
    add_library(grains_${name} INTERFACE)
    target_include_directories(grains_${name} INTERFACE ${PROJECT_SOURCE_DIR}/${M_DIR}/include)
    target_link_libraries(grains_${name} INTERFACE ${deps} ${M_PUBLIC_LIBS})
  endif()
  set_property(GLOBAL APPEND PROPERTY GRAINS_MODULES grains_${name})
endfunction()
