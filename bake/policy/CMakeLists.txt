# nanoflann (header-only, Debian libnanoflann-dev) for the bake's k-nearest-neighbour queries.
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)
anima_add_module(anima_bake_policy EXPORT_NAME bake_policy
  PUBLIC_DEPS anima_bake_pack anima_control anima_constraints anima_bake_matching anima_baselines
  PRIVATE_DEPS Eigen3::Eigen)
target_include_directories(anima_bake_policy PRIVATE ${NANOFLANN_INCLUDE_DIR})
# The pose-variance expansion fit (src/pose_expansion.cpp): its N x N by N x S products go to
# OpenBLAS's dgemm when bake/latent found it (EIGEN_USE_BLAS for that file only), else Eigen's.
if(ANIMA_LATENT_BLAS AND ANIMA_OPENBLAS_LIBRARY)
  target_link_libraries(anima_bake_policy PRIVATE ${ANIMA_OPENBLAS_LIBRARY})
  set_source_files_properties(src/pose_expansion.cpp PROPERTIES COMPILE_DEFINITIONS
    "EIGEN_USE_BLAS;ANIMA_HAVE_OPENBLAS")
endif()
