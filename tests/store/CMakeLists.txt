seedlab_test(store_tests DEPS seedlab_store)
