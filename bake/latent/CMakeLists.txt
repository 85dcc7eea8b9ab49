anima_add_module(anima_bake_latent EXPORT_NAME bake_latent
  PUBLIC_DEPS anima_bake_pack anima_bake_preview anima_latent PRIVATE_DEPS Eigen3::Eigen)
# Training speed (docs/benchmarks.md#training-at-the-papers-scale). With OpenBLAS (Debian:
# libopenblas-dev) the N x N work goes to its optimised, CPU-dispatched kernels: the connectivity
# prior's eigendecomposition to LAPACK dsytrd + dstemr with the eigenvectors kept implicit (dsyevd
# as the fallback), the GP terms' Cholesky factorisations and inverses
# to dpotrf / dpotrs / dpotri, and every large Eigen product to dgemm / dsyrk (EIGEN_USE_BLAS, set
# for this library's sources only; its public headers do not include Eigen). OpenBLAS is linked
# by its own name, so the system's libblas.so.3 / liblapack.so.3 alternatives do not matter.
# Without OpenBLAS: reference LAPACK's MRRR tridiagonal solver (liblapack-dev) between Eigen's
# tridiagonalisation and back-transformation, else Eigen alone. ANIMA_LATENT_BLAS=OFF forces the
# fallback (for comparisons).
option(ANIMA_LATENT_BLAS "Train latent models with OpenBLAS when it is installed" ON)
if(ANIMA_LATENT_BLAS)
  find_library(ANIMA_OPENBLAS_LIBRARY NAMES openblas
    PATHS /usr/lib/x86_64-linux-gnu/openblas-pthread /usr/lib/aarch64-linux-gnu/openblas-pthread)
endif()
if(ANIMA_LATENT_BLAS AND ANIMA_OPENBLAS_LIBRARY)
  message(STATUS "anima: latent training uses OpenBLAS (${ANIMA_OPENBLAS_LIBRARY})")
  target_link_libraries(anima_bake_latent PRIVATE ${ANIMA_OPENBLAS_LIBRARY})
  target_compile_definitions(anima_bake_latent PRIVATE ANIMA_HAVE_OPENBLAS ANIMA_HAVE_LAPACK
    EIGEN_USE_BLAS)
else()
  find_package(LAPACK QUIET)
  if(LAPACK_FOUND)
    message(STATUS "anima: latent training uses reference LAPACK's dstemr and Eigen (no OpenBLAS: "
      "install libopenblas-dev: about 2.6x faster training of large sets)")
    target_link_libraries(anima_bake_latent PRIVATE LAPACK::LAPACK)
    target_compile_definitions(anima_bake_latent PRIVATE ANIMA_HAVE_LAPACK)
  else()
    message(STATUS "anima: latent training uses Eigen only (install libopenblas-dev: about "
      "2.6x faster training of large sets)")
  endif()
endif()
