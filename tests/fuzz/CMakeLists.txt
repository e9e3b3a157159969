# libFuzzer harnesses (clang, -DSTOREY_FUZZ=ON) on arbitrary bytes: the scanner, parser and
# formatter; the checker and interpreter with whole-scene validation; the whole compiler.
foreach(name fuzz_parse fuzz_load fuzz_compile)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE storey::script storey_build_flags)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/script/src)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
