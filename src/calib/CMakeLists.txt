coplanar_add_module(calib
  SOURCES calibrate.cc
  DEPS coplanar_video coplanar_core opencv_core opencv_imgproc opencv_calib3d
       opencv_imgcodecs)
