coplanar_add_module(render
  SOURCES animation.cc overlay.cc
  DEPS coplanar_io coplanar_core opencv_core opencv_imgproc)
