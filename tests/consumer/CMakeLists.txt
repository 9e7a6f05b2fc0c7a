# A downstream project using an installed amflat (exercised by the `install_consumer` test).
cmake_minimum_required(VERSION 3.22)
project(amflat_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(amflat REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE amflat::sim)
