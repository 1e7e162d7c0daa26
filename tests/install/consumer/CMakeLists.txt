# A project that uses an installed hinfdob through its CMake package.
cmake_minimum_required(VERSION 3.18)
project(hinfdob_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(hinfdob CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE hinfdob::synth hinfdob::io)
