springbok_add_gtest(firmware_app_tests SOURCES mit_codec_test.cpp controller_test.cpp startup_log_test.cpp transport_test.cpp LIBS springbok::firmware_app)
