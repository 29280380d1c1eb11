cmake_minimum_required(VERSION 3.16)
project(coplanar VERSION 0.9.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(COPLANAR_BUILD_TESTS "Build the GoogleTest suite" ON)
option(COPLANAR_BUILD_BENCHMARKS "Build the Google Benchmark targets" OFF)
option(COPLANAR_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(COPLANAR_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang)" OFF)

include(cmake/Dependencies.cmake)

add_compile_options(-Wall -Wextra -Wpedantic -Wno-deprecated-declarations)
if(COPLANAR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(COPLANAR_BUILD_FUZZERS)
  add_compile_options(
    -fsanitize=fuzzer-no-link,address,undefined,float-cast-overflow
    -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

configure_file(cmake/version.h.in ${CMAKE_BINARY_DIR}/generated/coplanar/version.h @ONLY)

# Modules in dependency order (docs/reference.md "Style"); each folder defines
# the target coplanar_<module>.
set(COPLANAR_MODULES core video synth detect track label solve io analysis render report calib pipeline)
foreach(module IN LISTS COPLANAR_MODULES)
  if(EXISTS ${CMAKE_SOURCE_DIR}/src/${module}/CMakeLists.txt)
    add_subdirectory(src/${module})
  endif()
endforeach()

add_subdirectory(apps)

if(COPLANAR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(COPLANAR_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
if(COPLANAR_BUILD_BENCHMARKS)
  add_subdirectory(tests/benchmarks)
endif()
