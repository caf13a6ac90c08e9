# sam_edit: the browser editor of sam-annotate edit --serve (session, HTTP server, page).
# No LibTorch. HTTP: cpp-httplib from Debian (docs/editor.md says why).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)

set(SAM_EDIT_PAGE ${CMAKE_CURRENT_SOURCE_DIR}/page/index.html ${CMAKE_CURRENT_SOURCE_DIR}/page/editor.js
    ${CMAKE_CURRENT_SOURCE_DIR}/page/editor.css)
set(SAM_EDIT_ASSETS ${CMAKE_CURRENT_BINARY_DIR}/assets.cpp)
add_custom_command(
  OUTPUT ${SAM_EDIT_ASSETS}
  COMMAND ${CMAKE_COMMAND} -DPAGE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/page -DOUTPUT=${SAM_EDIT_ASSETS} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${SAM_EDIT_PAGE} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "Embedding the editor page"
  VERBATIM)

add_library(sam_edit session.cpp server.cpp ${SAM_EDIT_ASSETS})
target_include_directories(sam_edit PUBLIC ${SAM_INCLUDE_DIR} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sam_edit PUBLIC sam_graph sam_io sam_draw sam_osm nlohmann_json::nlohmann_json ${OpenCV_LIBS}
                      PRIVATE PkgConfig::HTTPLIB Threads::Threads)
