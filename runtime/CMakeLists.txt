# libanima_runtime: C++20 standard library, GLM and Eigen (header-only) and nothing else.
file(GLOB_RECURSE ANIMA_RUNTIME_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(anima_runtime STATIC ${ANIMA_RUNTIME_SOURCES})
add_library(Anima::anima_runtime ALIAS anima_runtime)
target_include_directories(anima_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(anima_runtime PUBLIC glm::glm PRIVATE Eigen3::Eigen)
target_compile_definitions(anima_runtime PUBLIC GLM_FORCE_XYZW_ONLY GLM_ENABLE_EXPERIMENTAL)
anima_warnings(anima_runtime)
