# A project outside holocast that uses its installed package: configure with
#   cmake -S samples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<holocast's install prefix>
cmake_minimum_required(VERSION 3.25)
project(holocast_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(holocast 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE holocast::holocast)
