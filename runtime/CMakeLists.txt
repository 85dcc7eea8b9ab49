# The runtime: one static library per module, C++20 standard library and GLM only. Modules link
# only what they declare here; runtime code never includes bake, sample or platform headers.
#
#   core       skeleton, pose, transforms, clips, FK, skinning, the pack container and its sections
#   latent     the latent motion model (Levine et al. 2012 §4, §6.2-6.3)       -> core
#   character  frame stages, tasks, motion methods, characters, batch update -> core
#   constraints  IK, foot-skate cleanup, the constrained pose solve (§6.1)  -> character, latent
#   segments   segment databases, interpretation DP, assembly (Hsu et al. 2004) -> core
#   doodle     motion doodles: sketch recognition and keyframe synthesis (Thorne et al. 2004) -> character, constraints
#   control    latent controllers: policies (PLCY) and the per-frame controller -> latent, character
#   registry   default_section_registry(): every section kind the runtime knows  -> core, latent
#   planner    grasp-based walk/climb/swing/crawl planner (Kalisiak 1999)       -> core
add_subdirectory(core)
add_subdirectory(latent)
add_subdirectory(character)
add_subdirectory(segments)
#   matching   motion matching: feature database (MTCH), search, the MotionMethod -> core, character
#   registry   default_section_registry(): every section kind the runtime knows  -> core, latent, matching
add_subdirectory(core)
add_subdirectory(latent)
add_subdirectory(character)
add_subdirectory(matching)
add_subdirectory(control)
add_subdirectory(registry)
add_subdirectory(constraints)
add_subdirectory(doodle)
anima_add_umbrella(anima_runtime EXPORT_NAME runtime
  MODULES anima_core anima_latent anima_character anima_registry anima_constraints anima_segments)
add_subdirectory(planner)
anima_add_umbrella(anima_runtime EXPORT_NAME runtime
  MODULES anima_core anima_latent anima_character anima_registry)
target_link_libraries(anima_runtime INTERFACE anima_planner)
  MODULES anima_core anima_latent anima_character anima_registry anima_constraints anima_doodle)
  MODULES anima_core anima_latent anima_character anima_matching anima_registry)
  MODULES anima_core anima_latent anima_character anima_control anima_registry)
