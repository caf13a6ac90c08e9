sam_add_test(NAME edit_session_test SOURCES session_test.cpp LIBS sam_edit sam_io)
# The server's API over real HTTP (cpp-httplib's client against the server on a free port).
sam_add_test(NAME edit_server_test SOURCES server_test.cpp LIBS sam_edit sam_io PkgConfig::HTTPLIB Threads::Threads)

# The editor in a real headless browser (Debian's chromium over its debugging protocol);
# skipped with a message when chromium or python3-websocket is missing.
add_test(NAME edit_browser_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.py --tool $<TARGET_FILE:sam-annotate>
                 --map ${CMAKE_SOURCE_DIR}/examples/cross/cross.png --screenshot ${CMAKE_BINARY_DIR}/editor-screenshot.png)
set_tests_properties(edit_browser_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180)
