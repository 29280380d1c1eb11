coplanar_add_module(core
  SOURCES camera.cc csv.cc error.cc lens_check.cc markers.cc output_dir.cc progress.cc tracks.cc trajectories.cc utf8.cc config_tree.cc
  DEPS Eigen3::Eigen opencv_core opencv_imgproc opencv_calib3d PkgConfig::YAML)
