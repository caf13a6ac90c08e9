sam_add_test(NAME edges_test SOURCES sinkhorn_test.cpp neighbours_test.cpp assemble_test.cpp LIBS sam_edges)
