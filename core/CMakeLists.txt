add_library(storey_core
  src/dataset.cpp
  src/diagnostic.cpp
  src/file_io.cpp
  src/occupancy_grid.cpp
  src/odometry_noise.cpp
  src/progress.cpp)
add_library(storey::core ALIAS storey_core)
set_target_properties(storey_core PROPERTIES EXPORT_NAME core)
target_include_directories(storey_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_definitions(storey_core PUBLIC STOREY_VERSION="${PROJECT_VERSION}")
target_link_libraries(storey_core PUBLIC Eigen3::Eigen fmt::fmt PRIVATE storey_build_flags yaml-cpp ZLIB::ZLIB)
install(TARGETS storey_core EXPORT storeyTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
