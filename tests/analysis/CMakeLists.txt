coplanar_add_test(test_analysis UNIT
  SOURCES c3d_export_test.cc filter_test.cc gait_test.cc hip_flexion_test.cc world_frame_test.cc
  DEPS coplanar_analysis)
# End to end on synthetic clips (synth -> run -> gait vs the truth's).
if(TARGET coplanar_pipeline AND TARGET coplanar_synth)
  coplanar_add_test(test_analysis_clips
    SOURCES gait_clip_test.cc
    DEPS coplanar_analysis coplanar_pipeline coplanar_synth coplanar_io)
endif()
