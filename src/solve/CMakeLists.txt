coplanar_add_module(solve
  SOURCES geometry.cc genetic.cc refine.cc windows.cc solver.cc chain_solver.cc
          chain_fit.cc solve_leg.cc clip_model.cc
          clip_outputs.cc clip_covariance.cc
  DEPS coplanar_core Ceres::ceres)
