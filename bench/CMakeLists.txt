# Benchmarks print figures; they never pass or fail on time.
#   build/bench/compile_bench     scene scripts to .glb, 1k to 100k elements
#   build/bench/render_bench      frames per second of the renderer
#   bash bench/render_bench.sh    the renderer beside three.js in headless Chromium
#   build/bench/sim_bench         simulated seconds per wall second, dataset sizes
#   build/bench/slam_bench        2D SLAM on the Intel log: relation errors, speed, memory
#   build/bench/slam_relation_audit  the Intel log's scans against its reference relations
#   build/bench/slam_noise_bench  2D SLAM on ACES and Freiburg 079 with odometry noise: ATE
#   build/bench/slam_logs_bench   2D SLAM on every shared corrected log, four odometry noises, seeds
#   build/bench/semantics_bench   walls, doorways, floors, obstacles: the survey against its world, real maps
#   build/bench/flights_bench     stairs and ramps end to end on held-out generated worlds
#   build/bench/buildings_bench   generated buildings through the whole pipeline, default settings
#   build/bench/vo_bench          stereo visual odometry through a simulated run's transitions
add_executable(compile_bench compile_bench.cpp)
target_link_libraries(compile_bench PRIVATE storey::script fmt::fmt storey_build_flags)

add_executable(render_bench render_bench.cpp)
target_link_libraries(render_bench PRIVATE storey::renderer fmt::fmt storey_build_flags)
target_compile_definitions(render_bench PRIVATE STOREY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE storey::sim storey_build_flags)
target_compile_definitions(sim_bench PRIVATE STOREY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(slam_bench slam_bench.cpp)
target_link_libraries(slam_bench PRIVATE storey::slam fmt::fmt storey_build_flags)
target_compile_definitions(slam_bench PRIVATE STOREY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(slam_relation_audit slam_relation_audit.cpp)
target_link_libraries(slam_relation_audit PRIVATE storey::slam fmt::fmt storey_build_flags)
target_compile_definitions(slam_relation_audit PRIVATE STOREY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(semantics_bench semantics_bench.cpp)
target_link_libraries(semantics_bench PRIVATE storey::semantics storey::script storey::slam fmt::fmt
  opencv_imgcodecs storey_build_flags)
target_compile_definitions(semantics_bench PRIVATE STOREY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(flights_bench flights_bench.cpp)
target_link_libraries(flights_bench PRIVATE storey::semantics storey::sim storey::slam
  storey::script fmt::fmt storey_build_flags)

add_executable(slam_noise_bench slam_noise_bench.cpp)
target_link_libraries(slam_noise_bench PRIVATE storey::slam fmt::fmt storey_build_flags)
target_compile_definitions(slam_noise_bench PRIVATE STOREY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(vo_bench vo_bench.cpp)
target_link_libraries(vo_bench PRIVATE storey::slam fmt::fmt storey_build_flags)
target_compile_definitions(vo_bench PRIVATE STOREY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(slam_logs_bench slam_logs_bench.cpp)
target_link_libraries(slam_logs_bench PRIVATE storey::slam fmt::fmt CLI11::CLI11 storey_build_flags)
target_compile_definitions(slam_logs_bench PRIVATE STOREY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(buildings_bench buildings_bench.cpp)
target_link_libraries(buildings_bench PRIVATE storey::semantics storey::sim storey::slam
  storey::script CLI11::CLI11 fmt::fmt opencv_core opencv_imgproc opencv_imgcodecs storey_build_flags)
