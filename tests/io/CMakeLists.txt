coplanar_add_test(test_io UNIT
  SOURCES angles_test.cc bvh_test.cc c3d_test.cc eval_test.cc json_test.cc summary_test.cc trc_test.cc
  DEPS coplanar_io)
# legs.bvh in Blender and Assimp (outside programs, not in the unit label).
coplanar_add_test(test_outside_readers
  SOURCES outside_readers_test.cc
  DEPS coplanar_io)
target_compile_definitions(test_outside_readers PRIVATE
  COPLANAR_TEST_SOURCE_DIR="${CMAKE_SOURCE_DIR}/tests")
