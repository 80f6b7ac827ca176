seedlab_test(engine_tests DEPS seedlab_engine)
# Kernel tests include the header-only sub-models ("models/...") directly.
target_include_directories(engine_tests PRIVATE ${CMAKE_SOURCE_DIR}/engine)
