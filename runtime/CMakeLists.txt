# The runtime: one static library per module, C++20 standard library and GLM only. Modules link
# only what they declare here; runtime code never includes bake, sample or platform headers.
#
#   core         skeleton, pose, transforms, clips, FK, skinning, the pack container and its sections
#   latent       the latent motion model (Levine et al. 2012 §4, §6.2-6.3)                 -> core
#   character    frame stages, tasks, motion methods, characters, batch, inertialization -> core
#   constraints  two-bone IK, foot-skate cleanup, the constrained pose solve (§6.1)      -> character, latent, control
#   control      latent controllers: policies (PLCY) and the per-frame controller       -> latent, character
#   matching     motion matching: feature database (MTCH), search, the MotionMethod     -> core, character
#   baselines    motion-field and motion-graph controllers (Fig. 6 baselines)   -> core, character
#   segments     segment databases, interpretation DP, assembly (Hsu et al. 2004)       -> core
#   doodle       motion doodles: sketch recognition and keyframe synthesis (Thorne 2004) -> character, constraints
#   planner      grasp-based walk/climb/swing/crawl planner (Kalisiak 1999)             -> core
#   registry     default_section_registry(): every section kind the runtime knows
#                -> core, latent, control, matching, segments
set(ANIMA_RUNTIME_MODULES core latent character constraints control matching baselines segments doodle planner
    registry)
foreach(module ${ANIMA_RUNTIME_MODULES})
  add_subdirectory(${module})
endforeach()
list(TRANSFORM ANIMA_RUNTIME_MODULES PREPEND anima_)
anima_add_umbrella(anima_runtime EXPORT_NAME runtime MODULES ${ANIMA_RUNTIME_MODULES})
