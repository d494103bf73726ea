cmake_minimum_required(VERSION 3.25)
project(myxo VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MYXO_WERROR "Treat warnings as errors" OFF)
option(MYXO_SANITIZE "Build with AddressSanitizer and UBSan" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(MYXO_WERROR)
  add_compile_options(-Werror)
endif()
if(MYXO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  # GCC 12 with -fsanitize reports std::variant<..., std::string> moves (myxo/keys.hpp's KeyValue)
  # as "may be used uninitialized" at -O2: a false positive of the instrumented code. The
  # Release build keeps the warning as an error.
  add_compile_options(-Wno-maybe-uninitialized)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)

enable_testing()

add_subdirectory(sim)
add_subdirectory(tools)
add_subdirectory(render)
add_subdirectory(cli)
add_subdirectory(tests)
add_subdirectory(bench)
option(MYXO_FUZZ "Build the libFuzzer targets in fuzz/ (clang++ only; see fuzz/CMakeLists.txt)" OFF)
if(MYXO_FUZZ)
  add_subdirectory(fuzz)
endif()
