file(GLOB policy_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
vla_add_test(policy_tests MODULE policy TORCH SOURCES ${policy_tests} LIBS vla_policy vla_text
             vla_test_support_torch)
