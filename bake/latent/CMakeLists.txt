anima_add_module(anima_bake_latent EXPORT_NAME bake_latent
  PUBLIC_DEPS anima_bake_pack anima_bake_preview anima_latent PRIVATE_DEPS Eigen3::Eigen)
# Optional: LAPACK's MRRR tridiagonal eigensolver makes the connectivity prior about 2.5x faster
# (src/connectivity.cpp, docs/latent-model.md). Debian: liblapack-dev.
find_package(LAPACK QUIET)
if(LAPACK_FOUND)
  target_link_libraries(anima_bake_latent PRIVATE LAPACK::LAPACK)
  target_compile_definitions(anima_bake_latent PRIVATE ANIMA_HAVE_LAPACK)
endif()
