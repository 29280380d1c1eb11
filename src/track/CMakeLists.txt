coplanar_add_module(track
  SOURCES tracker.cc
  DEPS coplanar_core coplanar_detect)
