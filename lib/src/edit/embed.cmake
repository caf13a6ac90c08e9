# Writes OUTPUT (a .cpp) defining sam::edit::page::<name> as std::string_view for each page
# file in PAGE_DIR (the list below and assets.hpp must agree), so that the editor's page ships
# inside the binary with no build step of its own. Run by the build (cmake -P) whenever a page
# file changes.
set(out "// Generated from lib/src/edit/page by embed.cmake: do not edit.\n#include \"assets.hpp\"\n\nnamespace sam::edit::page {\n")
foreach(name IN ITEMS index.html editor.js editor.css)
  set(f ${PAGE_DIR}/${name})
  string(MAKE_C_IDENTIFIER ${name} id)
  file(READ ${f} text)
  string(FIND "${text}" ")sam_page\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "${f} contains the raw-string delimiter )sam_page\"")
  endif()
  string(APPEND out "extern const std::string_view ${id};\nconst std::string_view ${id} = R\"sam_page(${text})sam_page\";\n")
endforeach()
string(APPEND out "}  // namespace sam::edit::page\n")
file(WRITE ${OUTPUT}.tmp "${out}")
file(RENAME ${OUTPUT}.tmp ${OUTPUT})
