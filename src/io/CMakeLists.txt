coplanar_add_module(io
  SOURCES angles.cc bvh.cc c3d_reader.cc c3d_writer.cc eval.cc json.cc mot.cc summary.cc trc.cc
  DEPS coplanar_core coplanar_solve)
