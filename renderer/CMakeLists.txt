add_library(storey_renderer
  src/egl_context.cpp
  src/model.cpp
  src/camera.cpp
  src/renderer.cpp
  src/frame_writer.cpp
  src/walkthrough.cpp
  src/tinygltf_implementation.cpp)
# Debian's header, not its warnings.
set_source_files_properties(src/tinygltf_implementation.cpp PROPERTIES COMPILE_OPTIONS -w)
add_library(storey::renderer ALIAS storey_renderer)
set_target_properties(storey_renderer PROPERTIES EXPORT_NAME renderer)
target_include_directories(storey_renderer PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(storey_renderer
  PUBLIC storey::core storey::script Eigen3::Eigen
  PRIVATE storey_build_flags nlohmann_json::nlohmann_json PkgConfig::EGL PkgConfig::OPENGL
          opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio fmt::fmt Threads::Threads)
install(TARGETS storey_renderer EXPORT storeyTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The same tinygltf settings wherever its header is included.
target_compile_definitions(storey_renderer PRIVATE TINYGLTF_NO_STB_IMAGE TINYGLTF_NO_STB_IMAGE_WRITE)
