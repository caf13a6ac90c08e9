# Man pages (issue 13). docs/man/TOOL.md is the one source of each tool's reference: md2man.py
# turns it into build/man/man1/TOOL.1 (installed) and its EXAMPLES into the --help footers
# (sam/cli/tool_examples.hpp, the interface target sam_tool_examples that every tool links);
# tests/man checks the pages against each tool's --help and runs the examples.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
include(GNUInstallDirs)

set(SAM_MAN_PAGES sam-annotate sam-eval sam-model sam-nav sam-read sam-synth sam-train-export)
set(SAM_MAN_DIR ${CMAKE_BINARY_DIR}/man/man1)
set(converter ${CMAKE_CURRENT_SOURCE_DIR}/md2man.py)
set(pages)
set(sources)
foreach(page IN LISTS SAM_MAN_PAGES)
  set(md ${CMAKE_CURRENT_SOURCE_DIR}/${page}.md)
  list(APPEND sources ${md})
  add_custom_command(OUTPUT ${SAM_MAN_DIR}/${page}.1
                     COMMAND Python3::Interpreter ${converter} man --version ${PROJECT_VERSION} ${md} ${SAM_MAN_DIR}/${page}.1
                     DEPENDS ${md} ${converter}
                     COMMENT "Man page ${page}.1")
  list(APPEND pages ${SAM_MAN_DIR}/${page}.1)
endforeach()
add_custom_target(sam_man_pages ALL DEPENDS ${pages})

# The header is rewritten only when the examples change (a byproduct, so Ninja restats it): an
# edit elsewhere in a page does not recompile the tools.
set(examples_header ${CMAKE_BINARY_DIR}/generated/sam/cli/tool_examples.hpp)
set(examples_stamp ${CMAKE_CURRENT_BINARY_DIR}/tool_examples.stamp)
add_custom_command(OUTPUT ${examples_stamp}
                   BYPRODUCTS ${examples_header}
                   COMMAND Python3::Interpreter ${converter} examples ${examples_header} ${sources}
                   COMMAND ${CMAKE_COMMAND} -E touch ${examples_stamp}
                   DEPENDS ${sources} ${converter}
                   COMMENT "The tools' --help examples from docs/man")
add_custom_target(sam_tool_examples_header DEPENDS ${examples_stamp})
add_library(sam_tool_examples INTERFACE)
target_include_directories(sam_tool_examples INTERFACE ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(sam_tool_examples INTERFACE CLI11::CLI11)
add_dependencies(sam_tool_examples sam_tool_examples_header)

install(FILES ${pages} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
