# The bake side: one static library per module plus the anima-bake command (bake/tools).
#
#   pack      payload writer, section encoders, atomic writes, text dump -> runtime core, latent, registry
#   import    BVH and glTF importers, glTF exporter                        -> pack
#   preview   software rasterizer and clip contact sheets (PNG)            -> pack
#   latent    GPLVM training with the connectivity prior, latent plots     -> pack, preview, runtime latent
#   policy    value iteration for latent controllers (PLCY), evaluation     -> pack, matching, runtime control, baselines
#   pipeline  the content manifest and `anima-bake build`                  -> pack
#   cleanup   foot-skate cleanup of a pack's clips (`anima-bake cleanup`)  -> pack, runtime constraints
#   segments  segment databases: cuts, beats, clustering, SEGD encoder     -> pack, runtime segments
#   planner   planner scenario files (JSON) for `anima-bake plan` and the game -> runtime planner
#   matching  motion-matching feature database (MTCH) build and encoder    -> pack, runtime matching
#   baselines value iteration for the Fig. 6 baselines (fields, graph), eval subjects -> policy, matching, runtime baselines
find_package(TinyGLTF REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

set(ANIMA_BAKE_MODULES pack import preview latent policy pipeline cleanup planner segments matching baselines)
foreach(module ${ANIMA_BAKE_MODULES})
  add_subdirectory(${module})
endforeach()
list(TRANSFORM ANIMA_BAKE_MODULES PREPEND anima_bake_)
anima_add_umbrella(anima_bake EXPORT_NAME bake MODULES ${ANIMA_BAKE_MODULES})

file(GLOB ANIMA_BAKE_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/*.cpp)
add_executable(anima-bake ${ANIMA_BAKE_TOOL_SOURCES})
target_link_libraries(anima-bake PRIVATE anima_bake CLI11::CLI11)
target_link_libraries(anima-bake PRIVATE anima_doodle)  # anima-bake doodle (cmd_doodle.cpp)
anima_warnings(anima-bake)
install(TARGETS anima-bake EXPORT animaTargets RUNTIME DESTINATION bin)
