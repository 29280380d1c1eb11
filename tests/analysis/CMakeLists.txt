coplanar_add_test(test_analysis
  SOURCES filter_test.cc world_frame_test.cc gait_test.cc
  DEPS coplanar_analysis)
