coplanar_add_module(video
  SOURCES video_reader.cc video_writer.cc bgr_converter.cc frame_pixels.cc
  DEPS coplanar_core PkgConfig::FFMPEG opencv_core opencv_imgproc)
