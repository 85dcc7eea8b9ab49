# Render tests (ctest label `render`): run anima-game headless on the default Vulkan device
# (lavapipe on CI machines) and check its screenshots, exit codes and validation-layer output.
if(TARGET anima-game)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(ANIMA_RENDER_STB REQUIRED IMPORTED_TARGET stb)
  file(GLOB RENDER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/render/*.cpp)
  # shadow_receivers.cpp: the game's one piece of pure geometry the tests call directly.
  # locomotion.cpp: free roam's method switcher, tested on the runtime directly.
  anima_add_test_suite(anima_render_tests LABELS render
    SOURCES ${RENDER_TESTS} ${CMAKE_SOURCE_DIR}/samples/game/shadow_receivers.cpp
            ${CMAKE_SOURCE_DIR}/samples/game/locomotion.cpp
    LIBS PkgConfig::ANIMA_RENDER_STB glm::glm anima_runtime anima_bake_matching)
  target_include_directories(anima_render_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                                                        ${CMAKE_SOURCE_DIR}/samples/game)
  target_compile_definitions(anima_render_tests PRIVATE
    ANIMA_GAME_SCRIPTS="${CMAKE_SOURCE_DIR}/samples/game/scripts"
    ANIMA_PACKS_DIR="${CMAKE_BINARY_DIR}/packs")
  # The scenes use build/packs/humanoid.anpk when the content build (part of ALL) has made it,
  # else the built-in rig; the content dependency is not forced. The latent-view test trains its
  # own small model pack with anima-bake embed at test time.
  add_dependencies(anima_render_tests anima-game anima-bake)
else()
  # No anima-game here (no Vulkan headers or glslang at configure time): the render suite cannot
  # be built, which is a visible skip outside CI and a failure with CI=true, not a silent absence.
  add_test(NAME "render: the render suite is built (needs anima-game)"
    COMMAND ${CMAKE_COMMAND} -DMODE=unavailable
            "-DWHAT=anima-game is not built, so the render suite is absent"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/harness/check_skip_rule.cmake)
  set_tests_properties("render: the render suite is built (needs anima-game)" PROPERTIES
    LABELS render SKIP_REGULAR_EXPRESSION "ANIMA-SKIP")
endif()
