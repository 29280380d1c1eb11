coplanar_add_module(solve
  SOURCES geometry.cc genetic.cc refine.cc windows.cc solver.cc
  DEPS coplanar_core)
