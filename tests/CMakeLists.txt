find_package(GTest REQUIRED)
find_package(TinyGLTF REQUIRED)
include(GoogleTest)

set(STOREY_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data")

#One executable per module; the private headers of a module are visible to its own tests.
function(storey_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;INCLUDES" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main storey_build_flags)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests ${T_INCLUDES})
  target_compile_definitions(${name} PRIVATE
    STOREY_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    STOREY_SHARED_DATA="${STOREY_SHARED_DATA}"
    STOREY_BINARY="$<TARGET_FILE:storey>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${T_TIMEOUT})
endfunction()

storey_test(core_test
  SOURCES core/diagnostic_test.cpp core/file_io_test.cpp core/dataset_test.cpp
          core/occupancy_grid_test.cpp core/odometry_noise_test.cpp core/level_maps_test.cpp
          core/time_series_test.cpp core/statistics_test.cpp core/rotation_test.cpp
          core/trajectory_test.cpp
  LIBS storey::core ZLIB::ZLIB opencv_core opencv_imgproc opencv_imgcodecs)

storey_test(script_test
  SOURCES script/lexer_test.cpp script/parser_test.cpp script/checker_test.cpp
          script/interpreter_test.cpp script/validate_test.cpp script/elements_test.cpp
          script/gltf_writer_test.cpp script/formatter_test.cpp script/export_test.cpp
          script/docs_test.cpp script/textures_test.cpp script/schema_test.cpp
  LIBS storey::script assimp::assimp TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json fmt::fmt
  INCLUDES ${PROJECT_SOURCE_DIR}/script/src)

storey_test(renderer_test
  SOURCES renderer/egl_context_test.cpp renderer/model_test.cpp renderer/camera_test.cpp
          renderer/renderer_test.cpp renderer/frame_writer_test.cpp renderer/reference_test.cpp
          renderer/walkthrough_test.cpp
  LIBS storey::renderer nlohmann_json::nlohmann_json opencv_core opencv_imgproc
       opencv_imgcodecs opencv_videoio fmt::fmt)

storey_test(sim_test
  SOURCES sim/sim_test.cpp sim/buildings_test.cpp sim/config_test.cpp sim/ground_worlds_test.cpp
          sim/survey_plan_test.cpp
  LIBS storey::sim opencv_core opencv_imgcodecs fmt::fmt)

storey_test(slam_test
  SOURCES slam/evaluation_test.cpp slam/scan_matching_test.cpp slam/slam_2d_test.cpp slam/options_test.cpp
          slam/visual_odometry_test.cpp slam/mapping_test.cpp slam/probability_grid_test.cpp
          slam/level_identity_test.cpp
  LIBS storey::slam)

#The stages end to end : simulates a tour, maps it and extracts its building; seconds in
#RelWithDebInfo, minutes under the sanitizers.
storey_test(pipeline_test
  SOURCES pipeline/pipeline_test.cpp
  LIBS storey::slam storey::sim storey::semantics storey::script
  TIMEOUT 900)

storey_test(semantics_test
  SOURCES semantics/walls_test.cpp semantics/building_test.cpp semantics/ground_profile_test.cpp
          semantics/ground_classifier_test.cpp semantics/ground_training_test.cpp
          semantics/evaluation_test.cpp semantics/flights_test.cpp
          semantics/options_test.cpp
  LIBS storey::semantics storey::script opencv_core opencv_imgcodecs
  INCLUDES ${PROJECT_SOURCE_DIR}/semantics/src)

storey_test(cli_test
  SOURCES cli/cli_test.cpp cli/cli_stages_test.cpp cli/cli_safety_test.cpp
  LIBS storey::core storey::slam fmt::fmt)
add_dependencies(cli_test storey)

#Writes the ```scene blocks of a markdown file as files(for the validator test below).
add_executable(extract_snippets script/extract_snippets.cpp)
target_link_libraries(extract_snippets PRIVATE storey::core storey_build_flags)

#Every example and every documented snippet through the Khronos glTF - Validator.
find_program(STOREY_NODE node)
set(STOREY_VALIDATOR "${PROJECT_SOURCE_DIR}/tools/validator/validate.mjs")
if(STOREY_NODE AND EXISTS "${PROJECT_SOURCE_DIR}/tools/validator/node_modules/gltf-validator")
  add_test(NAME gltf_validator
    COMMAND ${CMAKE_COMMAND} -DSTOREY=$<TARGET_FILE:storey> -DNODE=${STOREY_NODE}
      -DEXTRACT=$<TARGET_FILE:extract_snippets>
      -DVALIDATOR=${STOREY_VALIDATOR} -DSOURCE=${PROJECT_SOURCE_DIR}
      -DOUT=${CMAKE_CURRENT_BINARY_DIR}/validator
      -P ${CMAKE_CURRENT_SOURCE_DIR}/validate_outputs.cmake)
  set_tests_properties(gltf_validator PROPERTIES TIMEOUT 600)
else()
  message(WARNING "node or tools/validator/node_modules missing (run tools/install-deps.sh): "
                  "the glTF-Validator test is not run")
endif()

if(STOREY_FUZZ)
  add_subdirectory(fuzz)
endif()

#find_package(storey) from an installed tree, in a program of its own.
if(NOT STOREY_SANITIZE AND NOT STOREY_FUZZ)
  add_test(NAME cmake_package
    COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSOURCE=${PROJECT_SOURCE_DIR}
      -DWORK=${CMAKE_CURRENT_BINARY_DIR}/package -P ${CMAKE_CURRENT_SOURCE_DIR}/package_test.cmake)
  set_tests_properties(cmake_package PROPERTIES TIMEOUT 300)
endif()

#Every C++ file is in the layout of.clang - format.
find_program(STOREY_CLANG_FORMAT clang-format)
if(STOREY_CLANG_FORMAT)
  file(GLOB_RECURSE storey_sources CONFIGURE_DEPENDS
    ${PROJECT_SOURCE_DIR}/core/*.cpp ${PROJECT_SOURCE_DIR}/core/*.hpp
    ${PROJECT_SOURCE_DIR}/script/*.cpp ${PROJECT_SOURCE_DIR}/script/*.hpp
    ${PROJECT_SOURCE_DIR}/renderer/*.cpp ${PROJECT_SOURCE_DIR}/renderer/*.hpp
    ${PROJECT_SOURCE_DIR}/sim/*.cpp ${PROJECT_SOURCE_DIR}/sim/*.hpp
    ${PROJECT_SOURCE_DIR}/slam/*.cpp ${PROJECT_SOURCE_DIR}/slam/*.hpp
    ${PROJECT_SOURCE_DIR}/semantics/*.cpp ${PROJECT_SOURCE_DIR}/semantics/*.hpp
    ${PROJECT_SOURCE_DIR}/cli/*.cpp ${PROJECT_SOURCE_DIR}/cli/*.hpp
    ${PROJECT_SOURCE_DIR}/tests/*.cpp ${PROJECT_SOURCE_DIR}/tests/*.hpp
    ${PROJECT_SOURCE_DIR}/bench/*.cpp)
  add_test(NAME clang_format COMMAND ${STOREY_CLANG_FORMAT} --dry-run --Werror ${storey_sources})
endif()
