sam_add_test(NAME eval_test
  SOURCES hungarian_test.cpp match_test.cpp evaluate_test.cpp report_test.cpp
  LIBS sam_eval sam_io nlohmann_json::nlohmann_json)
sam_add_test(NAME sam_eval_cli_test SOURCES sam_eval_cli_test.cpp LIBS sam_io nlohmann_json::nlohmann_json)
add_dependencies(sam_eval_cli_test sam-eval)
