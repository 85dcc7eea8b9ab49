add_executable(anima-embed main.cpp)
target_link_libraries(anima-embed PRIVATE anima::character)
anima_warnings(anima-embed)
