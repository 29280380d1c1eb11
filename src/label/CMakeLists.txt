coplanar_add_module(label
  SOURCES labeller.cc
  DEPS coplanar_core coplanar_track)
