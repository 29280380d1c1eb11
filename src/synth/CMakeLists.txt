coplanar_add_module(synth
  SOURCES synth.cc synth_motion.cc synth_scene.cc synth_render.cc mocap_reader.cc mocap_motion.cc
  DEPS coplanar_core coplanar_io coplanar_video Eigen3::Eigen opencv_core opencv_imgproc)
