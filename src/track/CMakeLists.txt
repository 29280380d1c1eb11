coplanar_add_module(track
  SOURCES tracker.cc blob_tracks.cc marker_shape.cc leg_binding.cc
          leg_acquisition.cc
  DEPS coplanar_core coplanar_detect)
