coplanar_add_test(test_video UNIT
  SOURCES video_reader_test.cc video_writer_test.cc frame_pixels_test.cc
  DEPS coplanar_video)
