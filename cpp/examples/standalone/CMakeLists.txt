# A controller project outside the cmlarm tree: it only knows the installed package.
cmake_minimum_required(VERSION 3.18)
project(cmlarm_reach_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(cmlarm 0.1 CONFIG REQUIRED)
add_executable(reach_example ../reach_example.cpp)
target_link_libraries(reach_example PRIVATE cmlarm::cmlarm)
