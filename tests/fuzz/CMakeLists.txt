# libFuzzer harnesses (clang, -DSTOREY_FUZZ=ON): the scanner and parser, and the checker and
# interpreter with whole-scene validation, on arbitrary bytes.
foreach(name fuzz_parse fuzz_load)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE storey::script storey_build_flags)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/script/src)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
