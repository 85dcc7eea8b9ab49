add_executable(anima-embed main.cpp)
target_link_libraries(anima-embed PRIVATE anima_runtime)
anima_warnings(anima-embed)
