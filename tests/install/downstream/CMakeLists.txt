# A project outside burrow that uses the installed package, as a user's would.
cmake_minimum_required(VERSION 3.25)
project(burrow_downstream LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(burrow 0.1 REQUIRED)
add_executable(downstream main.cc)
target_link_libraries(downstream PRIVATE burrow::map burrow::io burrow::recording)
