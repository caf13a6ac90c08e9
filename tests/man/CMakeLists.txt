# The man pages against the tools (issue 13): every tool has a page that renders without a groff
# warning, the long options of each (sub)command's --help and its page are the same, and --help
# ends with the page's examples. man_examples.TOOL runs that page's examples as written (the
# blocks not marked no-test), in a scratch folder that sees the source tree's examples/ and models/.
set(SAM_MAN_TEST ${CMAKE_CURRENT_SOURCE_DIR}/man_pages_test.py)
set(SAM_MAN_TEST_ARGS --tools ${CMAKE_BINARY_DIR}/tools --source ${CMAKE_SOURCE_DIR} --man ${CMAKE_BINARY_DIR}/man/man1)
add_test(NAME man_pages COMMAND /usr/bin/python3 ${SAM_MAN_TEST} ${SAM_MAN_TEST_ARGS})
set_tests_properties(man_pages PROPERTIES TIMEOUT 300)
foreach(page IN ITEMS sam-annotate sam-eval sam-model sam-nav sam-read sam-synth sam-train-export)
  add_test(NAME man_examples.${page}
           COMMAND /usr/bin/python3 ${SAM_MAN_TEST} ${SAM_MAN_TEST_ARGS} --run-examples ${page}
                   --scratch ${CMAKE_BINARY_DIR}/scratch/man_examples/${page})
  set_tests_properties(man_examples.${page} PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
endforeach()
