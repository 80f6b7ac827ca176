seedlab_test(media_tests DEPS seedlab_media)
