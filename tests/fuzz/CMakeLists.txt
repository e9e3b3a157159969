# libFuzzer harnesses (clang, -DSTOREY_FUZZ=ON) on arbitrary bytes, one per reader, each with its
# seed corpus in tests/fuzz/NAME_corpus (the script harnesses share corpus/).

# A harness NAME.cpp linked with LIBS; SCRIPT_INTERNALS adds script/src to its includes.
function(storey_add_fuzzer name)
  cmake_parse_arguments(FUZZ "SCRIPT_INTERNALS" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${FUZZ_LIBS} storey_build_flags)
  if(FUZZ_SCRIPT_INTERNALS)
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/script/src)
  endif()
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

# The script: the scanner, parser and formatter; the checker and interpreter with whole-scene
# validation; the whole compiler.
foreach(name fuzz_parse fuzz_load fuzz_compile)
  storey_add_fuzzer(${name} LIBS storey::script SCRIPT_INTERNALS)
endforeach()
# The renderer's glTF loader.
storey_add_fuzzer(fuzz_gltf LIBS storey::renderer)
# Readers that take a path (fuzz_file.hpp writes the input to a file of the process's own):
# the settings files of map, extract and simulate; the trajectory files; a scene's model files
# through assimp, as the compiler's element builder reads them.
storey_add_fuzzer(fuzz_settings LIBS storey::slam storey::semantics storey::sim)
storey_add_fuzzer(fuzz_trajectory LIBS storey::core storey::renderer)
storey_add_fuzzer(fuzz_model LIBS storey::script SCRIPT_INTERNALS)
# The CARMEN log reader (plain or gzip), the map_server map reader, the dataset's small files.
foreach(name fuzz_carmen fuzz_map fuzz_dataset)
  storey_add_fuzzer(${name} LIBS storey::core)
endforeach()
