add_executable(storey main.cpp config.cpp train.cpp)
# OpenCV's image codecs (the debug images) come through storey::semantics: naming them here too
# reorders the link line, and LeakSanitizer's tracer then crashes at the exit of a render with
# video (CliRender.WritesAVideoWithoutImages under ASan).
target_link_libraries(storey PRIVATE storey::semantics storey::slam storey::sim storey::renderer storey::script storey::core CLI11::CLI11 fmt::fmt yaml-cpp storey_build_flags)
install(TARGETS storey)
