coplanar_add_test(test_core
  SOURCES camera_test.cc csv_test.cc output_dir_test.cc cli_test.cc
  DEPS coplanar_core)
