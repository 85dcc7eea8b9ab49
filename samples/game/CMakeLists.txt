# anima-game: the Vulkan + GLFW sample game (build/bin/anima-game).
# Needs Vulkan (with glslangValidator), GLFW, X11 with Xext, Dear ImGui and stb (Debian:
# libvulkan-dev, glslang-tools, libglfw3-dev, libx11-dev, libxext-dev, libimgui-dev, libstb-dev;
# scripts/setup.sh installs them). When one
# is missing the game is skipped with a warning so the libraries and tools still build.
find_package(Vulkan COMPONENTS glslangValidator)
find_package(glfw3 QUIET)
find_package(X11 QUIET)  # Xlib + MIT-SHM (Xext) for x11_present.cpp
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(IMGUI QUIET IMPORTED_TARGET imgui)
  pkg_check_modules(STB QUIET IMPORTED_TARGET stb)
endif()
set(IMGUI_BACKEND_DIR /usr/share/doc/libimgui-dev/examples/backends CACHE PATH
    "Folder holding imgui_impl_glfw.cpp and imgui_impl_vulkan.cpp")
set(_anima_game_missing)
if(NOT Vulkan_FOUND OR NOT Vulkan_GLSLANG_VALIDATOR_EXECUTABLE)
  list(APPEND _anima_game_missing "Vulkan + glslangValidator")
endif()
if(NOT glfw3_FOUND)
  list(APPEND _anima_game_missing "GLFW 3")
endif()
if(NOT X11_FOUND OR NOT X11_Xext_FOUND)
  list(APPEND _anima_game_missing "X11 with Xext")
endif()
if(NOT IMGUI_FOUND OR NOT EXISTS ${IMGUI_BACKEND_DIR}/imgui_impl_vulkan.cpp)
  list(APPEND _anima_game_missing "Dear ImGui with its backend sources")
endif()
if(NOT STB_FOUND)
  list(APPEND _anima_game_missing "stb")
endif()
if(_anima_game_missing)
  message(WARNING "anima-game is not built: missing ${_anima_game_missing}")
  return()
endif()

# Shaders: GLSL -> SPIR-V as C arrays (k_<name>_<stage>), embedded so the binary runs from anywhere.
set(ANIMA_SHADER_DIR ${CMAKE_SOURCE_DIR}/shaders)
set(ANIMA_SPIRV_DIR ${CMAKE_BINARY_DIR}/shaders)
file(MAKE_DIRECTORY ${ANIMA_SPIRV_DIR})
set(ANIMA_SHADER_HEADERS)
foreach(src scene.vert scene.frag ground.vert ground.frag shadow.vert sky.vert sky.frag line.vert line.frag
            image.vert image.frag)
  string(REPLACE "." "_" var ${src})
  set(out ${ANIMA_SPIRV_DIR}/${var}.h)
  add_custom_command(OUTPUT ${out}
    COMMAND ${Vulkan_GLSLANG_VALIDATOR_EXECUTABLE} --quiet --target-env vulkan1.2
            -I${ANIMA_SHADER_DIR} --vn k_${var} -o ${out} ${ANIMA_SHADER_DIR}/${src}
    DEPENDS ${ANIMA_SHADER_DIR}/${src} ${ANIMA_SHADER_DIR}/common.glsl ${ANIMA_SHADER_DIR}/shadow.glsl
    COMMENT "glslangValidator ${src}" VERBATIM)
  list(APPEND ANIMA_SHADER_HEADERS ${out})
endforeach()
add_custom_target(anima_game_shaders DEPENDS ${ANIMA_SHADER_HEADERS})

# Dear ImGui's GLFW and Vulkan backends ship as example sources in Debian's libimgui-dev.
add_library(anima_imgui_backends STATIC ${IMGUI_BACKEND_DIR}/imgui_impl_glfw.cpp
                                        ${IMGUI_BACKEND_DIR}/imgui_impl_vulkan.cpp)
target_include_directories(anima_imgui_backends PUBLIC /usr/include/imgui/backends)
target_link_libraries(anima_imgui_backends PUBLIC PkgConfig::IMGUI glfw Vulkan::Vulkan)

# Every .cpp here and in modes/ (one file per game mode, see mode.h).
file(GLOB ANIMA_GAME_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/modes/*.cpp)
add_executable(anima-game ${ANIMA_GAME_SOURCES})
add_dependencies(anima-game anima_game_shaders)
target_include_directories(anima-game PRIVATE ${ANIMA_SPIRV_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(anima-game PRIVATE anima_bake_segments)  # path_follow: the default walk database
target_link_libraries(anima-game PRIVATE anima_runtime anima_imgui_backends PkgConfig::STB
                                         Vulkan::Vulkan glfw X11::X11 X11::Xext)
# The climbing-gym mode reads planner scenarios (bake/planner) from the source tree's content.
target_link_libraries(anima-game PRIVATE anima_bake_planner)
target_link_libraries(anima-game PRIVATE anima_bake_matching)  # free roam: MTCH built at load
target_compile_definitions(anima-game PRIVATE ANIMA_PLANNER_CONTENT="${CMAKE_SOURCE_DIR}/content/planner")
anima_warnings(anima-game)
