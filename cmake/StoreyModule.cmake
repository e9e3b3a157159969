# storey_add_module(NAME SOURCES ... PUBLIC ... PRIVATE ...): the library storey_NAME (alias
# storey::NAME, exported as NAME) of the module folder it is called from, its public headers under
# include/, storey's warnings and sanitizers, and its installation.
function(storey_add_module name)
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(storey_${name} ${M_SOURCES})
  add_library(storey::${name} ALIAS storey_${name})
  set_target_properties(storey_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(storey_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(storey_${name} PUBLIC ${M_PUBLIC} PRIVATE storey_build_flags ${M_PRIVATE})
  install(TARGETS storey_${name} EXPORT storeyTargets)
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
