storey_add_module(renderer
  SOURCES src/egl_context.cpp src/model.cpp src/gltf_files.cpp src/gltf_accessors.cpp src/materials.cpp
          src/animation.cpp src/camera.cpp src/renderer.cpp src/shaders.cpp src/label_colors.cpp
          src/frame_writer.cpp src/walkthrough.cpp src/tinygltf_implementation.cpp
  PUBLIC storey::core storey::script Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json PkgConfig::EGL PkgConfig::OPENGL opencv_core
          opencv_imgproc opencv_imgcodecs opencv_videoio fmt::fmt Threads::Threads)
# Debian's header, not its warnings.
set_source_files_properties(src/tinygltf_implementation.cpp PROPERTIES COMPILE_OPTIONS -w)
# The same tinygltf settings wherever its header is included.
target_compile_definitions(storey_renderer PRIVATE TINYGLTF_NO_STB_IMAGE TINYGLTF_NO_STB_IMAGE_WRITE)
