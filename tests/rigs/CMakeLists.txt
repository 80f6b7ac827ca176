seedlab_test(rigs_tests DEPS seedlab_rigs)
