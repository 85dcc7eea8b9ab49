add_subdirectory(humanoid)
# Default content: content/anima.json baked into ${CMAKE_BINARY_DIR}/packs as part of ALL, one
# Ninja edge per bake step (cmake/AnimaBake.cmake, docs/content-pipeline.md).
option(ANIMA_BAKE_MOTIONDATA
  "Also bake the manifest entries that import ../shared/motiondata (never needed by default)" OFF)

set(_anima_motiondata "")
if(ANIMA_BAKE_MOTIONDATA)
  set(_anima_motiondata_dir "${ANIMA_SHARED_DIR}/motiondata")
  if(DEFINED ENV{ANIMA_MOTIONDATA})
    set(_anima_motiondata_dir "$ENV{ANIMA_MOTIONDATA}")
  endif()
  if(IS_DIRECTORY "${_anima_motiondata_dir}")
    set(_anima_motiondata MOTIONDATA "${_anima_motiondata_dir}")
  else()
    message(WARNING "ANIMA_BAKE_MOTIONDATA is ON but ${_anima_motiondata_dir} is absent; skipping those entries")
  endif()
endif()

anima_add_content(MANIFEST anima.json OUTPUT_DIR "${CMAKE_BINARY_DIR}/packs" TARGET anima_content
  ${_anima_motiondata})
