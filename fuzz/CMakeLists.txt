# libFuzzer targets (scripts/test --fuzz SECONDS): configured only with
# -DCOPLANAR_BUILD_FUZZERS=ON and clang, which then builds every module with
# -fsanitize=fuzzer-no-link,address,undefined,float-cast-overflow.
set(COPLANAR_FUZZ_TARGETS tracks_csv trc c3d markers_yaml camera)
foreach(target IN LISTS COPLANAR_FUZZ_TARGETS)
  add_executable(fuzz_${target} fuzz_${target}.cc)
  target_link_libraries(fuzz_${target} PRIVATE coplanar_core coplanar_io
    coplanar_synth)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
