springbok_add_gtest(model_tests SOURCES ad_smoke_test.cpp LIBS springbok::model)
