# OpenCV draws the trajectory over a level's map (level_maps.cpp).
storey_add_module(core
  SOURCES src/dataset.cpp src/diagnostic.cpp src/file_io.cpp src/input_files.cpp src/level_maps.cpp
          src/map_file.cpp src/occupancy_grid.cpp src/odometry_noise.cpp src/output_safety.cpp
          src/progress.cpp src/rotation.cpp
          src/statistics.cpp src/trajectory.cpp
  PUBLIC Eigen3::Eigen fmt::fmt
  PRIVATE yaml-cpp ZLIB::ZLIB opencv_core opencv_imgproc opencv_imgcodecs)
target_compile_definitions(storey_core PUBLIC STOREY_VERSION="${PROJECT_VERSION}")
