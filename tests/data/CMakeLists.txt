# Data safety suites (label data): every writer under an injected write failure (a full disk:
# vla/core/write_fault.h) keeps what it completed and resumes once space is back — the formats'
# writers directly and through the recorders that use them (vla_collect). The rest of this
# folder holds committed test fixtures.
vla_add_test(data_tests MODULE data SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/write_fault_test.cpp
             LIBS vla_data vla_collect vla_runtime)
vla_add_test(data_torch_tests MODULE data TORCH
             SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint_write_fault_torch_test.cpp
             LIBS vla_train)
