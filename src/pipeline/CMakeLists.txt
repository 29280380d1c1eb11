# The pipeline chains stages; each file here is one chain (track_video.cc:
# decode→detect→track→label; run.cc: the whole `coplanar run`).
file(GLOB COPLANAR_PIPELINE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(COPLANAR_PIPELINE_SOURCES)
  set(deps coplanar_core)
  foreach(module video synth detect track label solve io analysis render report)
    if(TARGET coplanar_${module})
      list(APPEND deps coplanar_${module})
    endif()
  endforeach()
  coplanar_add_module(pipeline SOURCES ${COPLANAR_PIPELINE_SOURCES} DEPS ${deps})
endif()
