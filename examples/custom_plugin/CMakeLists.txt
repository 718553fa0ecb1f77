# A third-party plugin, built against an installed fusegraph only:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<fusegraph prefix> && cmake --build build
#   FUSEGRAPH_PLUGIN_PATH=build fusegraph run pipeline.yaml
cmake_minimum_required(VERSION 3.20)
project(complementary_plugin LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(fusegraph 0.1 REQUIRED)
# From the package: builds MODULE fusegraph_complementary with the plugin manifest.
fusegraph_add_plugin(complementary SOURCES complementary_filter.cc)
