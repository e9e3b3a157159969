# A program outside storey that finds the installed package and links the scene compiler.
cmake_minimum_required(VERSION 3.25)
project(storey_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(storey REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE storey::script)
