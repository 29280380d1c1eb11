# report.html: its content from a real run, and the page in headless chromium.
coplanar_add_test(test_report
  SOURCES report_test.cc
  DEPS coplanar_report coplanar_pipeline coplanar_synth coplanar_io
       coplanar_video)
