coplanar_add_module(detect
  SOURCES detector.cc coarse_scan.cc refine.cc blob_measures.cc circle_fit.cc
          disc_fit.cc
  DEPS coplanar_core coplanar_video opencv_core opencv_imgproc)
