# anima_authoring: the default character "humanoid" (skeleton, procedural mannequin, authored
# clip library), built in code and written to a pack by `anima-bake author humanoid`.
file(GLOB ANIMA_AUTHORING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(anima_authoring STATIC ${ANIMA_AUTHORING_SOURCES})
target_include_directories(anima_authoring PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(anima_authoring PUBLIC anima_runtime)
anima_warnings(anima_authoring)

# The author command lives in anima-bake (bake/tools/cmd_author.cpp).
target_link_libraries(anima-bake PRIVATE anima_authoring)

# tests/bake/author/ checks the authored motion directly; the bake test suite is defined after
# content/, so the link is added once the top-level directory has been processed.
function(anima_authoring_link_tests)
  if(TARGET anima_bake_tests)
    target_link_libraries(anima_bake_tests PRIVATE anima_authoring)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL anima_authoring_link_tests)
