# coplanar calibrate on a chessboard clip rendered with a known lens.
coplanar_add_test(test_calib
  SOURCES calibrate_test.cc
  DEPS coplanar_calib coplanar_pipeline coplanar_synth coplanar_video
       opencv_imgcodecs)
