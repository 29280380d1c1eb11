# End-to-end tests of `coplanar run` / `coplanar eval` on synthetic clips.
if(TARGET coplanar_pipeline AND TARGET coplanar_synth)
  coplanar_add_test(test_pipeline
    SOURCES anchor_test.cc run_test.cc accuracy_test.cc batch_test.cc
      clip_model_run_test.cc options_cli_test.cc other_renderer_test.cc
      encode_queue_test.cc layout_test.cc
    DEPS coplanar_pipeline coplanar_synth coplanar_io coplanar_video)
endif()
