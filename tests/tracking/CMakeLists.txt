# Detection, tracking, labelling and pass 1 (`coplanar track`).
if(TARGET coplanar_pipeline AND TARGET coplanar_synth)
  coplanar_add_test(test_track
    SOURCES detector_test.cc tracker_test.cc labeller_test.cc
            track_video_test.cc tracks_csv_test.cc
            partial_marker_test.cc partial_h264_test.cc coverage_test.cc
            shaded_sphere_test.cc
    DEPS coplanar_pipeline coplanar_label coplanar_track coplanar_detect
         coplanar_synth coplanar_video)
endif()
