add_executable(storey main.cpp config.cpp)
target_link_libraries(storey PRIVATE storey::slam storey::sim storey::renderer storey::script storey::core CLI11::CLI11 fmt::fmt yaml-cpp storey_build_flags)
install(TARGETS storey)
