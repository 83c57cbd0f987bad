vantage_test(vantage_base_test
  SOURCES yaml_reader_test.cpp time_test.cpp pose2_test.cpp options_test.cpp
  LIBS vantage::base)
