# Google Benchmark targets, one bench_<name> per *_bench.cc (built with
# -DCOPLANAR_BUILD_BENCHMARKS=ON; run by scripts/bench).
file(GLOB COPLANAR_BENCH_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
foreach(source IN LISTS COPLANAR_BENCH_SOURCES)
  get_filename_component(stem ${source} NAME_WE)
  string(REGEX REPLACE "_bench$" "" name ${stem})
  add_executable(bench_${name} ${source})
  foreach(module IN LISTS COPLANAR_MODULES)
    if(TARGET coplanar_${module})
      target_link_libraries(bench_${name} PRIVATE coplanar_${module})
    endif()
  endforeach()
  target_link_libraries(bench_${name} PRIVATE benchmark::benchmark)
  target_include_directories(bench_${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
endforeach()
