seedlab_test(gap_tests DEPS seedlab_gap seedlab_rigs)
