# libFuzzer harnesses (clang, -DSTOREY_FUZZ=ON) on arbitrary bytes: the scanner, parser and
# formatter; the checker and interpreter with whole-scene validation; the whole compiler;
# the renderer's glTF loader.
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
