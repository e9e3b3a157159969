add_library(storey_script
  src/value.cpp
  src/lexer.cpp
  src/parser.cpp
  src/checker.cpp
  src/interpreter.cpp
  src/validate.cpp
  src/schema.cpp
  src/scene.cpp
  src/mesh.cpp
  src/elements.cpp
  src/textures.cpp
  src/gltf_writer.cpp
  src/formatter.cpp
  src/export.cpp)
add_library(storey::script ALIAS storey_script)
set_target_properties(storey_script PROPERTIES EXPORT_NAME script)
target_include_directories(storey_script PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(storey_script
  PUBLIC storey::core Eigen3::Eigen
  PRIVATE storey_build_flags nlohmann_json::nlohmann_json assimp::assimp PkgConfig::GLU PkgConfig::STB fmt::fmt)
install(TARGETS storey_script EXPORT storeyTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
