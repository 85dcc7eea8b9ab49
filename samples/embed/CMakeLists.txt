add_executable(anima-embed main.cpp)
target_link_libraries(anima-embed PRIVATE anima::character anima::registry)
target_include_directories(anima-embed PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
anima_warnings(anima-embed)
