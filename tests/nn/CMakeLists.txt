sam_add_test(NAME nn_test SOURCES supcon_test.cpp mobilenet_test.cpp model_file_test.cpp LIBS sam_nn)
target_precompile_headers(nn_test PRIVATE <torch/torch.h>)
