# libFuzzer harnesses (clang, -DSTOREY_FUZZ=ON) on arbitrary bytes: the scanner, parser and
# formatter; the checker and interpreter with whole-scene validation; the whole compiler;
# the renderer's glTF loader; the CARMEN log reader.

# the renderer's glTF loader; the map reader and the dataset's small files.
foreach(name fuzz_parse fuzz_load fuzz_compile)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE storey::script storey_build_flags)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/script/src)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()

# The renderer's glTF loader, with its own corpus (tests/fuzz/gltf_corpus).
add_executable(fuzz_gltf fuzz_gltf.cpp)
target_link_libraries(fuzz_gltf PRIVATE storey::renderer storey_build_flags)
target_compile_options(fuzz_gltf PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_gltf PRIVATE -fsanitize=fuzzer)

# Readers that take a path (fuzz_file.hpp writes the input to a file of the process's own):
# the settings files of map, extract and simulate; the trajectory files; a scene's model files
# through assimp, as the compiler's element builder reads them.
add_executable(fuzz_settings fuzz_settings.cpp)
target_link_libraries(fuzz_settings PRIVATE storey::slam storey::semantics storey::sim
  storey_build_flags)
add_executable(fuzz_trajectory fuzz_trajectory.cpp)
target_link_libraries(fuzz_trajectory PRIVATE storey::core storey::renderer storey_build_flags)
add_executable(fuzz_model fuzz_model.cpp)
target_link_libraries(fuzz_model PRIVATE storey::script storey_build_flags)
target_include_directories(fuzz_model PRIVATE ${PROJECT_SOURCE_DIR}/script/src)
foreach(name fuzz_settings fuzz_trajectory fuzz_model)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()

# The CARMEN log reader, plain or gzip, with its own corpus (tests/fuzz/carmen_corpus).
add_executable(fuzz_carmen fuzz_carmen.cpp)
target_link_libraries(fuzz_carmen PRIVATE storey::core storey_build_flags)
target_compile_options(fuzz_carmen PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_carmen PRIVATE -fsanitize=fuzzer)

# The map_server map reader and the dataset's small files, with their own corpora
# (tests/fuzz/map_corpus, tests/fuzz/dataset_corpus).
foreach(name fuzz_map fuzz_dataset)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE storey::core storey_build_flags)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
