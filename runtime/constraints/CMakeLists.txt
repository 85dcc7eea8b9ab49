anima_add_module(anima_constraints EXPORT_NAME constraints PUBLIC_DEPS anima_character anima_latent anima_control)
# The solvers never read errno: without it GCC and Clang emit sqrt as one instruction instead of a
# libm call (a third of the two-bone IK's time, docs/constraints.md).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(anima_constraints PRIVATE -fno-math-errno)
endif()
