# The trained stairs and ramps classifier (storey train ground-classifier) is built in.
set(STOREY_GROUND_CLASSIFIER_FILE ${CMAKE_CURRENT_SOURCE_DIR}/models/ground_classifier.yml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${STOREY_GROUND_CLASSIFIER_FILE})
file(READ ${STOREY_GROUND_CLASSIFIER_FILE} STOREY_GROUND_CLASSIFIER)
configure_file(src/builtin_model.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/builtin_model.cpp @ONLY)

# OpenCV's core is public: the debug images are cv::Mat. No SLAM: any SLAM's maps will do.
storey_add_module(semantics
  SOURCES ${CMAKE_CURRENT_BINARY_DIR}/builtin_model.cpp src/building.cpp src/evaluation.cpp
          src/flight_steps.cpp src/flights.cpp src/ground_classifier.cpp src/ground_frames.cpp
          src/ground_fusion.cpp src/ground_imu_check.cpp src/ground_labels.cpp src/ground_profile.cpp
          src/ground_training.cpp src/options.cpp src/wall_geometry.cpp src/walls.cpp
  PUBLIC storey::core storey::script opencv_core
  PRIVATE fmt::fmt yaml-cpp opencv_imgproc opencv_imgcodecs opencv_ml)
