# storey: robot recordings to multi-level semantic 3D building models.
cmake_minimum_required(VERSION 3.25)
project(storey VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

# Off by default: a user's build (any build type, a newer compiler) never fails on a warning. CI and
# developers turn it on (.ci/run, -DSTOREY_WERROR=ON).
option(STOREY_WERROR "Treat warnings as errors (CI and developers' builds)" OFF)
option(STOREY_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(STOREY_FUZZ "Build the libFuzzer harnesses (needs clang)" OFF)
option(STOREY_BUILD_TESTS "Build the tests" ON)
option(STOREY_BUILD_BENCH "Build the benchmarks" ON)

find_program(STOREY_CCACHE ccache)
if(STOREY_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${STOREY_CCACHE})
endif()

# Warnings and sanitizers apply to storey's own targets only (storey_set_warnings).
add_library(storey_build_flags INTERFACE)
target_compile_options(storey_build_flags INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${STOREY_WERROR}>:-Werror>)
# GCC 12 at -O3 (Release) reports libstdc++'s own std::string code: -Wrestrict in appends (GCC bug
# 105329) and -Wmaybe-uninitialized in temporaries' moves (bug 107138). Nothing of storey's to fix,
# so those two are off for Release builds with GCC before 13; every other build keeps them.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(storey_build_flags INTERFACE
    $<$<CONFIG:Release>:-Wno-restrict -Wno-maybe-uninitialized>)
endif()
# A program loads only the shared libraries it calls into: Debian's OpenCV image codecs bring
# some 120 libraries (GDAL among them) and 37 MB of resident memory to any program linked with
# them, which a static library's dependencies would otherwise give every program that links it.
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  target_link_options(storey_build_flags INTERFACE LINKER:--as-needed)
endif()
if(STOREY_SANITIZE)
  # -O1 as the sanitizers' documentation advises: a Debug build's -O0 makes the SLAM tests (Ceres
  # autodiff, Eigen) some 70 times slower than RelWithDebInfo.
  target_compile_options(storey_build_flags INTERFACE -fsanitize=address,undefined
    -fno-omit-frame-pointer -fno-sanitize-recover=undefined -O1)
  target_link_options(storey_build_flags INTERFACE -fsanitize=address,undefined)
endif()
if(STOREY_FUZZ)
  # Coverage instrumentation for every storey library; the harnesses add -fsanitize=fuzzer.
  target_compile_options(storey_build_flags INTERFACE -fsanitize=fuzzer-no-link,address
    -fno-omit-frame-pointer)
  target_link_options(storey_build_flags INTERFACE -fsanitize=address)
endif()

include(GNUInstallDirs)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(assimp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GLU REQUIRED IMPORTED_TARGET glu)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(OPENGL REQUIRED IMPORTED_TARGET opengl)
find_package(TinyGLTF REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(Threads REQUIRED)
find_package(embree 3 REQUIRED)
find_package(Ceres 2 REQUIRED)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(StoreyModule)

add_subdirectory(core)
add_subdirectory(script)
add_subdirectory(renderer)
add_subdirectory(sim)
add_subdirectory(slam)
add_subdirectory(semantics)
add_subdirectory(cli)

if(STOREY_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(STOREY_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# CMake package: find_package(storey) gives storey::core and storey::script.
include(CMakePackageConfigHelpers)
install(EXPORT storeyTargets NAMESPACE storey:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/storey)
configure_package_config_file(cmake/storeyConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/storeyConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/storey)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/storeyConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/storeyConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/storeyConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/storey)
install(TARGETS storey_build_flags EXPORT storeyTargets)
