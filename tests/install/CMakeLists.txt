# The installed-tree clients through CMake (tests/install/run.sh):
# find_package(crusher) and the imported targets, as a controller build
# would use them.  Not part of the project's own build.
cmake_minimum_required(VERSION 3.13)
project(crusher_clients LANGUAGES C CXX)

find_package(crusher 0.1 REQUIRED COMPONENTS crusher-fw)

set(warn -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Werror)

# C++ against the host library and against the firmware-capacity one
add_executable(client_cpp client.cpp)
target_link_libraries(client_cpp PRIVATE crusher::crusher)
add_executable(client_cpp_fw client.cpp)
target_link_libraries(client_cpp_fw PRIVATE crusher::crusher-fw)
set_target_properties(client_cpp client_cpp_fw PROPERTIES
  CXX_STANDARD 11 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_compile_options(client_cpp PRIVATE ${warn})
target_compile_options(client_cpp_fw PRIVATE ${warn})

# the C client through the CMake package as well
add_executable(client_c_cmake client.c)
target_link_libraries(client_c_cmake PRIVATE crusher::crusher)
set_target_properties(client_c_cmake PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)
target_compile_options(client_c_cmake PRIVATE ${warn} -Wvla)
