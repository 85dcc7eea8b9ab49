# libanima_bake (importers, trainers, solvers, pack writers) and the anima-bake command.
find_package(TinyGLTF REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

file(GLOB_RECURSE ANIMA_BAKE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(anima_bake STATIC ${ANIMA_BAKE_SOURCES})
target_include_directories(anima_bake PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(anima_bake PUBLIC anima_runtime PRIVATE Eigen3::Eigen TinyGLTF::TinyGLTF PkgConfig::STB)
anima_warnings(anima_bake)
# Optional: LAPACK's MRRR tridiagonal eigensolver makes the latent model's connectivity prior
# about 2.5x faster (bake/src/latent/connectivity.cpp, docs/latent-model.md). Debian: liblapack-dev.
find_package(LAPACK QUIET)
if(LAPACK_FOUND)
  target_link_libraries(anima_bake PRIVATE LAPACK::LAPACK)
  target_compile_definitions(anima_bake PRIVATE ANIMA_HAVE_LAPACK)
endif()

file(GLOB ANIMA_BAKE_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/*.cpp)
add_executable(anima-bake ${ANIMA_BAKE_TOOL_SOURCES})
target_link_libraries(anima-bake PRIVATE anima_bake CLI11::CLI11)
anima_warnings(anima-bake)
