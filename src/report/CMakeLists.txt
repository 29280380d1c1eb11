coplanar_add_module(report
  SOURCES report.cc report_data.cc report_sections.cc svg.cc
  DEPS coplanar_video coplanar_io coplanar_core opencv_core opencv_imgproc
       opencv_imgcodecs)
