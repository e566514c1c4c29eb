# Runtime suites (label runtime): the torch-free pieces (safety, scheduler, loop stats, the
# simulator as a robot, the executor with test robots and sources) in runtime_tests; the policy
# source, the executor with a real tiny policy and the session with episode logging in
# runtime_torch_tests.
file(GLOB runtime_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
file(GLOB runtime_torch_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_torch_test.cpp)
list(REMOVE_ITEM runtime_tests ${runtime_torch_tests})
vla_add_test(runtime_tests MODULE runtime SOURCES ${runtime_tests} LIBS vla_runtime)
vla_add_test(runtime_torch_tests MODULE runtime TORCH SOURCES ${runtime_torch_tests}
             LIBS vla_runtime vla_text vla_test_support_torch)
