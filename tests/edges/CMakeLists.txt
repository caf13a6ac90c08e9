sam_add_test(NAME edges_test SOURCES sinkhorn_test.cpp neighbours_test.cpp assemble_test.cpp LIBS sam_edges)
if(TARGET sam_edges_train)
  sam_add_test(NAME edges_train_test SOURCES train_test.cpp LIBS sam_edges_train sam_eval)
endif()
