sam_add_test(NAME eval_test
  SOURCES hungarian_test.cpp match_test.cpp evaluate_test.cpp report_test.cpp
  LIBS sam_eval sam_io nlohmann_json::nlohmann_json)
