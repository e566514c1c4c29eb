file(GLOB nn_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
vla_add_test(nn_tests MODULE nn TORCH SOURCES ${nn_tests} LIBS vla_nn vla_audio)
