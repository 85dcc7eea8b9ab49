# nanoflann (header-only, Debian libnanoflann-dev) for the bake's k-nearest-neighbour queries.
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)
anima_add_module(anima_bake_policy EXPORT_NAME bake_policy
  PUBLIC_DEPS anima_bake_pack anima_control anima_constraints anima_bake_matching anima_baselines)
target_include_directories(anima_bake_policy PRIVATE ${NANOFLANN_INCLUDE_DIR})
