coplanar_add_test(test_io UNIT
  SOURCES angles_test.cc bvh_test.cc c3d_test.cc eval_test.cc json_test.cc summary_test.cc trc_test.cc
  DEPS coplanar_io)
