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

file(GLOB ANIMA_BAKE_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/*.cpp)
add_executable(anima-bake ${ANIMA_BAKE_TOOL_SOURCES})
target_link_libraries(anima-bake PRIVATE anima_bake CLI11::CLI11)
anima_warnings(anima-bake)
