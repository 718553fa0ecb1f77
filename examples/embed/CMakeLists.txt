# A program that runs a fusegraph pipeline inside its own loop, built against an installed
# fusegraph only:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<fusegraph prefix> && cmake --build build
#   build/embed_orientation orientation.yaml walk.csv estimate.csv
cmake_minimum_required(VERSION 3.20)
project(embed_orientation LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(fusegraph 0.1 REQUIRED)
add_executable(embed_orientation main.cc)
# libfusegraph only: the plugins (gravity_monitor, attitude_filter) are loaded at run time from
# the installed plugin folder, as `fusegraph run` loads them.
target_link_libraries(embed_orientation PRIVATE fusegraph::framework)
