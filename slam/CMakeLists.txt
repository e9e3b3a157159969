add_library(storey_slam
  src/evaluation.cpp
  src/level_maps.cpp
  src/mapping.cpp
  src/options.cpp
  src/probability_grid.cpp
  src/scan_matching.cpp
  src/slam_2d.cpp
  src/visual_odometry.cpp)
add_library(storey::slam ALIAS storey_slam)
set_target_properties(storey_slam PROPERTIES EXPORT_NAME slam)
target_include_directories(storey_slam PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# OpenCV's core is public: visual odometry takes cv::Mat images.
target_link_libraries(storey_slam
  PUBLIC storey::core opencv_core
  PRIVATE storey_build_flags fmt::fmt Ceres::ceres yaml-cpp opencv_imgproc opencv_imgcodecs
    opencv_video)
install(TARGETS storey_slam EXPORT storeyTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
