sam_add_test(NAME sam_annotate_cli_test SOURCES sam_annotate_test.cpp LIBS sam_io)
add_dependencies(sam_annotate_cli_test sam-annotate)
