# The `storey` executable: main.cpp puts together the subcommands of commands/, one file each.
add_executable(storey
  main.cpp
  command.cpp
  compile_config.cpp
  commands/compile.cpp
  commands/eval.cpp
  commands/eval_semantics.cpp
  commands/export.cpp
  commands/extract.cpp
  commands/fmt.cpp
  commands/generate.cpp
  commands/kinds.cpp
  commands/map.cpp
  commands/plan.cpp
  commands/render.cpp
  commands/simulate.cpp
  commands/train.cpp)
# OpenCV's image codecs (the debug images) come through storey::semantics: naming them here too
# reorders the link line, and LeakSanitizer's tracer then crashes at the exit of a render with
# video (CliRender.WritesAVideoWithoutImages under ASan).
target_link_libraries(storey PRIVATE storey::semantics storey::slam storey::sim storey::renderer storey::script storey::core CLI11::CLI11 fmt::fmt yaml-cpp storey_build_flags)
install(TARGETS storey)
