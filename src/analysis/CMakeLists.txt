coplanar_add_module(analysis
  SOURCES c3d_export.cc exports.cc filter.cc gait.cc hip_flexion.cc world_frame.cc
  DEPS coplanar_core coplanar_io)
