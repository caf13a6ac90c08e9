# FindOsmium: libosmium is header-only and ships no CMake config, so this module finds its
# headers and the libraries its I/O needs: expat (XML), bzip2 (.osm.bz2), zlib (PBF blobs),
# protozero (PBF, header-only) and threads (the reader's worker thread). lz4 is optional
# (newer PBFs may use it); when found, OSMIUM_WITH_LZ4 is defined.
#
# Result: target Osmium::Osmium, variables Osmium_FOUND, Osmium_INCLUDE_DIR.
include(FindPackageHandleStandardArgs)

find_path(Osmium_INCLUDE_DIR osmium/version.hpp)
find_path(Protozero_INCLUDE_DIR protozero/version.hpp)
find_package(EXPAT QUIET)
find_package(BZip2 QUIET)
find_package(ZLIB QUIET)
find_package(Threads QUIET)
find_path(LZ4_INCLUDE_DIR lz4.h)
find_library(LZ4_LIBRARY lz4)

find_package_handle_standard_args(Osmium
  REQUIRED_VARS Osmium_INCLUDE_DIR Protozero_INCLUDE_DIR EXPAT_FOUND BZIP2_FOUND ZLIB_FOUND Threads_FOUND)

if(Osmium_FOUND AND NOT TARGET Osmium::Osmium)
  add_library(Osmium::Osmium INTERFACE IMPORTED)
  target_include_directories(Osmium::Osmium SYSTEM INTERFACE ${Osmium_INCLUDE_DIR} ${Protozero_INCLUDE_DIR})
  target_link_libraries(Osmium::Osmium INTERFACE EXPAT::EXPAT BZip2::BZip2 ZLIB::ZLIB Threads::Threads)
  if(LZ4_INCLUDE_DIR AND LZ4_LIBRARY)
    target_include_directories(Osmium::Osmium SYSTEM INTERFACE ${LZ4_INCLUDE_DIR})
    target_link_libraries(Osmium::Osmium INTERFACE ${LZ4_LIBRARY})
    target_compile_definitions(Osmium::Osmium INTERFACE OSMIUM_WITH_LZ4)
  endif()
endif()
mark_as_advanced(Osmium_INCLUDE_DIR Protozero_INCLUDE_DIR LZ4_INCLUDE_DIR LZ4_LIBRARY)
