storey_add_module(script
  SOURCES src/value.cpp src/lexer.cpp src/parser.cpp src/checker.cpp src/interpreter.cpp
          src/evaluate.cpp src/param_values.cpp src/validate.cpp src/schema.cpp src/scene.cpp
          src/mesh.cpp src/elements.cpp src/textures.cpp src/gltf_writer.cpp src/gltf_buffers.cpp
          src/camera_keys.cpp src/formatter.cpp src/export.cpp
  PUBLIC storey::core Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json assimp::assimp PkgConfig::GLU PkgConfig::STB fmt::fmt)
