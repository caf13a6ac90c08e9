sam_add_test(NAME io_test
  SOURCES graphml_test.cpp reference_json_test.cpp image_test.cpp file_test.cpp annotations_test.cpp map_list_test.cpp
  LIBS sam_io)
