add_library(storey_sim
  src/config.cpp
  src/ground_worlds.cpp
  src/world.cpp
  src/simulate.cpp)
add_library(storey::sim ALIAS storey_sim)
set_target_properties(storey_sim PROPERTIES EXPORT_NAME sim)
target_include_directories(storey_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(storey_sim
  PUBLIC storey::core storey::script storey::renderer Eigen3::Eigen
  PRIVATE storey_build_flags embree yaml-cpp opencv_core opencv_imgproc opencv_imgcodecs
          fmt::fmt)
install(TARGETS storey_sim EXPORT storeyTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
