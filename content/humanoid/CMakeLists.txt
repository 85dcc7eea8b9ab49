# anima_authoring: the default character "humanoid" (skeleton, procedural mannequin, authored
# clip library), built in code and written to a pack by `anima-bake author humanoid`.
file(GLOB ANIMA_AUTHORING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(anima_authoring STATIC ${ANIMA_AUTHORING_SOURCES})
target_include_directories(anima_authoring PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(anima_authoring PUBLIC anima_core)
anima_warnings(anima_authoring)

# The author command lives in anima-bake (bake/tools/cmd_author.cpp).
target_link_libraries(anima-bake PRIVATE anima_authoring)
