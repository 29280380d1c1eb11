include(GoogleTest)
# Paths tests may use: the built binary and the project's test data.
set(COPLANAR_TEST_DEFINES
  COPLANAR_TEST_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data"
  COPLANAR_SAMPLES_DIR="${CMAKE_SOURCE_DIR}/samples"
  COPLANAR_BINARY="$<TARGET_FILE:coplanar>")

# The unit-test executables (label "unit"): what the sanitizer build runs
# in CI (`scripts/test --sanitize --unit` builds only them and the CLI).
add_custom_target(unit_tests)

# coplanar_add_test(NAME [UNIT] SOURCES... DEPS ...): a GoogleTest executable.
function(coplanar_add_test name)
  cmake_parse_arguments(ARG "UNIT" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE ${COPLANAR_TEST_DEFINES})
  add_dependencies(${name} coplanar)
  set(labels "")
  if(ARG_UNIT)
    set(labels unit)
    add_dependencies(unit_tests ${name})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    PROPERTIES LABELS "${labels}")
endfunction()

file(GLOB COPLANAR_TEST_DIRS CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
foreach(file IN LISTS COPLANAR_TEST_DIRS)
  get_filename_component(dir ${file} DIRECTORY)
  get_filename_component(dirname ${dir} NAME)
  if(NOT dirname STREQUAL "benchmarks")
    add_subdirectory(${dir})
  endif()
endforeach()
