# A host project built against an installed Anima: find_package(anima), a bake step run by the
# installed anima-bake, and a program linking anima::runtime that loads the baked pack and steps
# characters through the public API (tests/install.cmake runs this in a temporary prefix).
cmake_minimum_required(VERSION 3.22)
project(AnimaConsumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(anima 0.1 REQUIRED)

set(pack ${CMAKE_BINARY_DIR}/packs/humanoid.anpk)
anima_add_bake_step(OUTPUT ${pack} COMMAND author humanoid -o ${pack} NAME "humanoid pack")
add_custom_target(consumer_packs ALL DEPENDS ${pack})

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE anima::runtime)
target_compile_definitions(consumer PRIVATE CONSUMER_PACK="${pack}")
add_dependencies(consumer consumer_packs)

# The bake libraries link too (a pipeline tool of the host's own).
add_executable(consumer_tool tool.cpp)
target_link_libraries(consumer_tool PRIVATE anima::bake)
