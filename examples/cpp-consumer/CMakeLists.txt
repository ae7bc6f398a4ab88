# A program of its own that uses the installed tava (cmake --install, or the Debian package tava-dev):
#   cmake -S examples/cpp-consumer -B consumer-build -DCMAKE_PREFIX_PATH=PREFIX && cmake --build consumer-build
#   consumer-build/tava_consumer
# It needs only tava's core and the core's own dependencies (Boost's headers, NLopt).
cmake_minimum_required(VERSION 3.25)
project(tava_consumer LANGUAGES CXX)

find_package(tava 0.1 REQUIRED COMPONENTS core)

add_executable(tava_consumer main.cpp)
target_link_libraries(tava_consumer PRIVATE tava::core)
