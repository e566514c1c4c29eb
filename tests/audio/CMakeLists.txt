file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
vla_add_test(audio_tests MODULE audio SOURCES ${tests} LIBS vla_audio)
# The DISABLED_ generators in docs_images_test.cpp write here when run by hand.
target_compile_definitions(audio_tests PRIVATE VLA_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")
