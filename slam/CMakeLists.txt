# OpenCV's core is public: visual odometry takes cv::Mat images.
storey_add_module(slam
  SOURCES src/backends.cpp src/evaluation.cpp src/level_identity.cpp src/mapping.cpp src/options.cpp src/probability_grid.cpp
          src/scan_inputs.cpp src/scan_matching.cpp src/slam_2d.cpp src/visual_odometry.cpp
  PUBLIC storey::core opencv_core
  PRIVATE fmt::fmt Ceres::ceres yaml-cpp opencv_imgproc opencv_imgcodecs opencv_video)
