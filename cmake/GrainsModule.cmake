# grains_module(NAME DIR <libshape|libdem> [DEPENDS m...] [PUBLIC_LIBS ...] [PRIVATE_LIBS ...]
#               [PRIVATE_INCLUDES ...] [SELF_REGISTERING subfolder...])
# Builds the static library grains_NAME from DIR/src/NAME/*.cpp with public headers in
# DIR/include (included as <grains/NAME/...>). A module with no sources yet is an interface
# target, so folders can be filled in one at a time.
# SELF_REGISTERING: the sources under these subfolders of src/NAME register themselves during
# static initialisation and no code names them (the engine's effects). A static library would
# let the linker drop them, so they form the object library grains_NAME_registered, listed in
# GRAINS_MODULES: every program linking the modules gets all of their objects.
include_guard(GLOBAL)
set_property(GLOBAL PROPERTY GRAINS_MODULES "")

function(grains_module name)
  cmake_parse_arguments(M "" "DIR" "DEPENDS;PUBLIC_LIBS;PRIVATE_LIBS;PRIVATE_INCLUDES;SELF_REGISTERING" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${M_DIR}/src/${name}/*.cpp)
  set(registered "")
  foreach(sub IN LISTS M_SELF_REGISTERING)
    file(GLOB_RECURSE r CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${M_DIR}/src/${name}/${sub}/*.cpp)
    list(APPEND registered ${r})
  endforeach()
  if(registered)
    list(REMOVE_ITEM srcs ${registered})
  endif()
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
  if(registered)
    add_library(grains_${name}_registered OBJECT ${registered})
    target_include_directories(grains_${name}_registered PRIVATE ${PROJECT_SOURCE_DIR}/${M_DIR}/src)
    target_link_libraries(grains_${name}_registered PUBLIC grains_${name} PRIVATE grains_warnings ${M_PRIVATE_LIBS})
    set_target_properties(grains_${name}_registered PROPERTIES POSITION_INDEPENDENT_CODE ON)
    set_property(GLOBAL APPEND PROPERTY GRAINS_MODULES grains_${name}_registered)
  endif()
endfunction()
