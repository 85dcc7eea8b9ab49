# The installed package (label `integration`): cmake --install into a temporary prefix, then a
# consumer project uses find_package(anima), the installed anima-bake and anima::runtime / bake.
add_test(NAME "install: a consumer project builds and runs against find_package(anima)"
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_BINARY_DIR}/test-tmp/install -P ${CMAKE_CURRENT_SOURCE_DIR}/install/run_consumer.cmake)
set_tests_properties("install: a consumer project builds and runs against find_package(anima)"
  PROPERTIES LABELS integration TIMEOUT 600)
