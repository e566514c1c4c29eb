# Simulator suites (label sim): the renderer, commands and the nav world in sim_tests; the
# dataset formats (module data) in sim_data_tests; the recorders are tested in tests/collect.
file(GLOB sim_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
file(GLOB data_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/data_*_test.cpp)
# The QA dataset suite tests vla_data too (its scene facts half lives in nav_scene_qa_test).
list(APPEND data_tests ${CMAKE_CURRENT_SOURCE_DIR}/qa_dataset_test.cpp)
list(REMOVE_ITEM sim_tests ${data_tests})
vla_add_test(sim_tests MODULE sim SOURCES ${sim_tests} LIBS vla_sim)
if(TARGET vla_data AND data_tests)
  # The schema test reads the files through the plain HDF5 C API, as an outside tool would.
  find_package(HDF5 REQUIRED COMPONENTS C)
  vla_add_test(sim_data_tests MODULE sim SOURCES ${data_tests} LIBS vla_data ${HDF5_C_LIBRARIES})
  target_include_directories(sim_data_tests PRIVATE ${HDF5_INCLUDE_DIRS})
endif()
