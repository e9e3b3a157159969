# Benchmarks print figures; they never pass or fail on time. Run: build/bench/compile_bench
add_executable(compile_bench compile_bench.cpp)
target_link_libraries(compile_bench PRIVATE storey::script fmt::fmt storey_build_flags)
