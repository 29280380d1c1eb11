# All third-party dependencies, from Debian packages (see README).
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
# Ceres Solver: the whole-clip model (sparse, autodiff, covariance).
find_package(Ceres REQUIRED)
find_package(PkgConfig REQUIRED)
# FFmpeg ships no CMake package.
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavformat libavcodec libswscale libavutil)
# libyaml, the reference YAML parser, reads camera and marker-set files
# (OpenCV 4.6's own YAML parser hangs on some malformed files).
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)
if(COPLANAR_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(COPLANAR_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# coplanar_add_module(NAME SOURCES... DEPS ...): one library target per stage.
function(coplanar_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(coplanar_${name} STATIC ${ARG_SOURCES})
  target_include_directories(coplanar_${name} PUBLIC
    ${CMAKE_SOURCE_DIR}/include ${CMAKE_BINARY_DIR}/generated)
  target_link_libraries(coplanar_${name} PUBLIC ${ARG_DEPS})
endfunction()
