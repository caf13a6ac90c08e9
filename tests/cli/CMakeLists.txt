sam_add_test(NAME sam_annotate_cli_test SOURCES sam_annotate_test.cpp LIBS sam_io)
add_dependencies(sam_annotate_cli_test sam-annotate)
sam_add_test(NAME sam_nav_cli_test SOURCES sam_nav_test.cpp LIBS sam_nav sam_io)
add_dependencies(sam_nav_cli_test sam-nav)
