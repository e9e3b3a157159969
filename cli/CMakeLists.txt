add_executable(storey main.cpp config.cpp)
target_link_libraries(storey PRIVATE storey::semantics storey::slam storey::sim storey::renderer storey::script storey::core CLI11::CLI11 fmt::fmt yaml-cpp opencv_imgcodecs storey_build_flags)
install(TARGETS storey)
