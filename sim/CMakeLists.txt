storey_add_module(sim
  SOURCES src/buildings.cpp src/config.cpp src/ground_worlds.cpp src/world.cpp src/simulate.cpp
    src/survey_plan.cpp
  PUBLIC storey::core storey::script storey::renderer Eigen3::Eigen
  PRIVATE embree yaml-cpp opencv_core opencv_imgproc opencv_imgcodecs fmt::fmt)
