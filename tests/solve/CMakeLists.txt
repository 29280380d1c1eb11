coplanar_add_test(test_solve
  SOURCES geometry_test.cc genetic_test.cc refine_test.cc windows_test.cc
          solver_test.cc solve_cli_test.cc scenario_test.cc clip_model_test.cc
  DEPS coplanar_solve coplanar_synth coplanar_io)
