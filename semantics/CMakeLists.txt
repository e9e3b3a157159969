# The trained stairs and ramps classifier (storey train ground-classifier) is built in.
set(STOREY_GROUND_CLASSIFIER_FILE ${CMAKE_CURRENT_SOURCE_DIR}/models/ground_classifier.yml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${STOREY_GROUND_CLASSIFIER_FILE})
file(READ ${STOREY_GROUND_CLASSIFIER_FILE} STOREY_GROUND_CLASSIFIER)
configure_file(src/builtin_model.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/builtin_model.cpp @ONLY)

add_library(storey_semantics
  ${CMAKE_CURRENT_BINARY_DIR}/builtin_model.cpp
  src/building.cpp
  src/evaluation.cpp
  src/flights.cpp
  src/ground_classifier.cpp
  src/ground_profile.cpp
  src/ground_training.cpp
  src/options.cpp
  src/walls.cpp)
add_library(storey::semantics ALIAS storey_semantics)
set_target_properties(storey_semantics PROPERTIES EXPORT_NAME semantics)
target_include_directories(storey_semantics PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# OpenCV's core is public: the debug images are cv::Mat.
target_link_libraries(storey_semantics
  PUBLIC storey::core storey::slam storey::script opencv_core
  PRIVATE storey_build_flags fmt::fmt yaml-cpp opencv_imgproc opencv_imgcodecs opencv_ml)
install(TARGETS storey_semantics EXPORT storeyTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
