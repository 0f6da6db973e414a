# A downstream project as a user writes one: finds the installed mvfusion, reads a scene model.
cmake_minimum_required(VERSION 3.25)
project(read_scene LANGUAGES CXX)
find_package(mvfusion 0.1 REQUIRED)
add_executable(read_scene read_scene.cc)
target_compile_features(read_scene PRIVATE cxx_std_20)
target_link_libraries(read_scene PRIVATE mvfusion::mvfusion)
