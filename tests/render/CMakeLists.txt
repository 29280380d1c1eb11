coplanar_add_test(test_render UNIT
  SOURCES animation_test.cc overlay_test.cc
  DEPS coplanar_render coplanar_video opencv_imgcodecs)
