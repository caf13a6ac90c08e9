sam_add_test(NAME graph_test SOURCES sam_test.cpp validate_test.cpp geometry_test.cpp ops_test.cpp LIBS sam_graph)
