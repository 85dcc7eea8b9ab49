# The bake side: one static library per module plus the anima-bake command (bake/tools).
#
#   pack      payload writer, section encoders, atomic writes, text dump -> runtime core, latent, registry
#   import    BVH and glTF importers, glTF exporter                        -> pack
#   preview   software rasterizer and clip contact sheets (PNG)            -> pack
#   latent    GPLVM training with the connectivity prior, latent plots     -> pack, preview, runtime latent
#   policy    value iteration for latent controllers (PLCY)         -> pack, runtime control
#   pipeline  the content manifest and `anima-bake build`                  -> pack
#   cleanup   foot-skate cleanup of a pack's clips (`anima-bake cleanup`)  -> pack, runtime constraints
#   segments  segment databases: cuts, beats, clustering, SEGD encoder     -> pack, runtime segments
#   planner   planner scenario files (JSON) for `anima-bake plan` and the game -> runtime planner
#   matching  motion-matching feature database (MTCH) build and encoder    -> pack, runtime matching
find_package(TinyGLTF REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

add_subdirectory(pack)
add_subdirectory(import)
add_subdirectory(preview)
add_subdirectory(latent)
add_subdirectory(policy)
add_subdirectory(pipeline)
add_subdirectory(cleanup)
add_subdirectory(planner)
add_subdirectory(segments)
anima_add_umbrella(anima_bake EXPORT_NAME bake
anima_add_umbrella(anima_bake EXPORT_NAME bake
  MODULES anima_bake_pack anima_bake_import anima_bake_preview anima_bake_latent anima_bake_pipeline)
  MODULES anima_bake_pack anima_bake_import anima_bake_preview anima_bake_latent anima_bake_pipeline anima_bake_cleanup anima_bake_segments target_link_libraries(anima_bake INTERFACE anima_bake_planner)
add_subdirectory(matching)
anima_add_umbrella(anima_bake EXPORT_NAME bake
  MODULES anima_bake_pack anima_bake_import anima_bake_preview anima_bake_latent anima_bake_pipeline anima_bake_matching)
  MODULES anima_bake_pack anima_bake_import anima_bake_preview anima_bake_latent anima_bake_policy anima_bake_pipeline)

file(GLOB ANIMA_BAKE_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/*.cpp)
add_executable(anima-bake ${ANIMA_BAKE_TOOL_SOURCES})
target_link_libraries(anima-bake PRIVATE anima_bake CLI11::CLI11)
target_link_libraries(anima-bake PRIVATE anima_doodle)  # anima-bake doodle (cmd_doodle.cpp)
anima_warnings(anima-bake)
install(TARGETS anima-bake EXPORT animaTargets RUNTIME DESTINATION bin)
