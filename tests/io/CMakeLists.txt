sam_add_test(NAME io_test
  SOURCES graphml_test.cpp reference_json_test.cpp image_test.cpp file_test.cpp annotations_test.cpp map_list_test.cpp
          model_dir_test.cpp
  LIBS sam_io)
# Model cards without LibTorch (issue 13): provenance fields, the date rule, re-carding.
sam_add_test(NAME model_card_test SOURCES model_card_test.cpp LIBS sam_io)
# The inputs archives hold (issue 12 part 2): 16-bit, palette, grey+alpha, 1-bit, EXIF-rotated,
# multi-page TIFF, PDF, GeoTIFF; the inputs are made with OpenCV and GDAL in the test.
sam_add_test(NAME image_formats_test SOURCES image_formats_test.cpp LIBS sam_io sam_osm GDAL::GDAL)
