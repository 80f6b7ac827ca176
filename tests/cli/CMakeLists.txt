seedlab_test(cli_tests DEPS seedlab_cli)
target_compile_definitions(cli_tests PRIVATE SEEDLAB_BINARY="$<TARGET_FILE:seedlab>")
add_dependencies(cli_tests seedlab)
