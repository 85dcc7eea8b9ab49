# The runtime: one static library per module, C++20 standard library and GLM only. Modules link
# only what they declare here; runtime code never includes bake, sample or platform headers.
#
#   core       skeleton, pose, transforms, clips, FK, skinning, the pack container and its sections
#   latent     the latent motion model (Levine et al. 2012 §4, §6.2-6.3)       -> core
#   character  frame stages, tasks, motion methods, characters, batch update -> core
#   control    latent controllers: policies (PLCY) and the per-frame controller -> latent, character
#   registry   default_section_registry(): every section kind the runtime knows  -> core, latent
add_subdirectory(core)
add_subdirectory(latent)
add_subdirectory(character)
add_subdirectory(control)
add_subdirectory(registry)
anima_add_umbrella(anima_runtime EXPORT_NAME runtime
  MODULES anima_core anima_latent anima_character anima_control anima_registry)
