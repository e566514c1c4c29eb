# Evaluator suites (label eval): the torch-free metrics (Riemannian distance, pose simulation,
# voting, Wilson interval, split) in eval_tests; the policy-driven offline and closed-loop runs
# and the report in eval_torch_tests.
file(GLOB eval_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
file(GLOB eval_torch_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_torch_test.cpp)
list(REMOVE_ITEM eval_tests ${eval_torch_tests})
vla_add_test(eval_tests MODULE eval SOURCES ${eval_tests} LIBS vla_eval)
vla_add_test(eval_torch_tests MODULE eval TORCH SOURCES ${eval_torch_tests}
             LIBS vla_eval vla_text vla_test_support_torch)
