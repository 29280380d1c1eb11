coplanar_add_test(test_core UNIT
  SOURCES camera_test.cc csv_test.cc output_dir_test.cc cli_test.cc
  DEPS coplanar_core)
# Issue 15: faults and hostile input through the CLI (docs/reliability.md).
if(TARGET coplanar_pipeline)
  coplanar_add_test(test_reliability UNIT
    SOURCES reliability_test.cc
    DEPS coplanar_pipeline coplanar_io coplanar_solve coplanar_synth coplanar_core)
endif()
