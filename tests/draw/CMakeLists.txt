sam_add_test(NAME draw_test SOURCES draw_test.cpp LIBS sam_draw EXPAT::EXPAT)
sam_add_test(NAME sam_annotate_draw_cli_test SOURCES sam_annotate_draw_test.cpp LIBS sam_io EXPAT::EXPAT)
add_dependencies(sam_annotate_draw_cli_test sam-annotate)
