seedlab_test(calib_tests DEPS seedlab_calib)
