coplanar_add_test(test_synth UNIT
  SOURCES synth_test.cc roundtrip_test.cc mocap_test.cc synth_cli_test.cc
          scenes_test.cc
  DEPS coplanar_synth coplanar_video)
