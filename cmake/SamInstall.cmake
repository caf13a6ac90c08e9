# What `cmake --install` puts where (issue 13), and the Debian package CPack makes from the same
# install: the tools (bin/), the bundled models (share/sam/models, found by the installed tools
# relative to their own binary: sam/io/model_dir.hpp), the static libraries and their public
# headers, the CMake package Sam (lib/cmake/Sam) and the pkg-config file sam.pc.
# README.md "Install" shows how to use them. Included from the top CMakeLists.txt after lib/ and
# tools/, so that every library target exists.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(SAM_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/Sam)

# Three export sets, so that find_package(Sam) for the graph and I/O needs neither LibTorch nor
# GDAL nor libosmium (their imported targets are looked up only for the component asking):
#   Sam (SamTargets.cmake):           graph io cli eval draw nav refine: Boost.Graph, OpenCV,
#                                     nlohmann_json, expat, CLI11
#   COMPONENTS geo (SamGeoTargets):   synth osm edit sim: + GDAL, libosmium, Eigen, cpp-httplib
#   COMPONENTS torch (SamTorchTargets): nn nodes edges train (roads): + LibTorch
# The libraries are static (lib/src/*/CMakeLists.txt build them so, and the tools link them so):
# a consumer links their dependencies too, which the package and sam.pc name.
set(SAM_EXPORT_core graph io cli eval draw nav refine)
set(SAM_EXPORT_geo synth osm edit sim)
set(SAM_EXPORT_torch nn nodes edges train roads)
set(SAM_EXPORT_core_FILE SamTargets)
set(SAM_EXPORT_geo_FILE SamGeoTargets)
set(SAM_EXPORT_torch_FILE SamTorchTargets)
set(SAM_COMPONENTS)  # the components this build has, for SamConfig.cmake
foreach(group core geo torch)
  set(targets)
  foreach(stage IN LISTS SAM_EXPORT_${group})
    if(NOT TARGET sam_${stage})
      continue()
    endif()
    # Sam::<stage> in the installed package (and as an alias here); C++20 travels with the target,
    # so a consumer need not set the standard itself.
    set_target_properties(sam_${stage} PROPERTIES EXPORT_NAME ${stage})
    target_compile_features(sam_${stage} PUBLIC cxx_std_20)
    add_library(Sam::${stage} ALIAS sam_${stage})
    list(APPEND targets sam_${stage})
    if(IS_DIRECTORY ${PROJECT_SOURCE_DIR}/lib/include/sam/${stage})
      install(DIRECTORY ${PROJECT_SOURCE_DIR}/lib/include/sam/${stage} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sam)
    endif()
  endforeach()
  if(NOT targets)
    continue()
  endif()
  install(TARGETS ${targets} EXPORT ${SAM_EXPORT_${group}_FILE}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT ${SAM_EXPORT_${group}_FILE} NAMESPACE Sam:: DESTINATION ${SAM_INSTALL_CMAKEDIR})
  if(NOT group STREQUAL "core")
    list(APPEND SAM_COMPONENTS ${group})
  endif()
endforeach()
install(FILES ${PROJECT_SOURCE_DIR}/lib/include/sam/error.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sam)

# The static archives keep their debug information in a plain install; an install with --strip
# (and so the Debian package, CPACK_STRIP_FILES) drops it, as CMake strips only executables and
# shared libraries. --strip-debug keeps the symbol table a linker needs.
install(CODE "
  if(CMAKE_INSTALL_DO_STRIP)
    file(GLOB _sam_archives \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/libsam_*.a\")
    foreach(_a IN LISTS _sam_archives)
      execute_process(COMMAND \"${CMAKE_STRIP}\" --strip-debug \"\${_a}\" COMMAND_ERROR_IS_FATAL ANY)
    endforeach()
  endif()")

# SamConfig.cmake: the dependencies each export set needs (find_dependency), then its targets.
# FindOsmium.cmake goes with it: libosmium ships no CMake config.
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/SamConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/SamConfig.cmake
                              INSTALL_DESTINATION ${SAM_INSTALL_CMAKEDIR})
# 0.x: a minor version may break the API, so only the same major.minor is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/SamConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/SamConfig.cmake ${PROJECT_BINARY_DIR}/SamConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/FindOsmium.cmake
        DESTINATION ${SAM_INSTALL_CMAKEDIR})

# sam.pc: one file for the LibTorch-, GDAL- and libosmium-free libraries (graph io cli eval draw
# nav). One file rather than one per library: the archives are static, so a program links only
# the objects it uses from them, and every one of them needs the same packages (OpenCV,
# nlohmann_json, expat) as sam_io; the others (GDAL, libosmium, LibTorch: no pkg-config file in
# Debian) are for the CMake package. prefix from ${pcfiledir}: the tree can be moved.
file(RELATIVE_PATH SAM_PC_TO_PREFIX /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
string(REGEX REPLACE "/$" "" SAM_PC_TO_PREFIX "${SAM_PC_TO_PREFIX}")
configure_file(${PROJECT_SOURCE_DIR}/cmake/sam.pc.in ${PROJECT_BINARY_DIR}/sam.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/sam.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# The bundled models and their cards' summary.
file(GLOB SAM_MODEL_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/models/*.pt ${PROJECT_SOURCE_DIR}/models/*.gln)
install(FILES ${SAM_MODEL_FILES} ${PROJECT_SOURCE_DIR}/models/README.md DESTINATION ${CMAKE_INSTALL_DATADIR}/sam/models)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/third_party_licenses/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/third_party_licenses)

# The Debian package: `cpack -G DEB` in the build folder writes sam_<version>_amd64.deb, made
# from the install above under /usr. Its Depends come from dpkg-shlibdeps (package dpkg-dev) on
# the tools: libtorch1.13, libopencv-*, libgdal32, libjemalloc2 and the rest. The headers and
# archives need the -dev packages named in Suggests to be linked against. Stripped (the tools
# and, by the rule above, the archives): 13 MB, 26 MB installed, where the RelWithDebInfo
# install is 700 MB of mostly debug information; no -dbg package is made (build from source to
# debug). gzip, not xz: xz made 9 MB, but the whole cpack run took 23 s of CPU instead of 8 s
# (measured on the shared 2-core machine).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME sam)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Scene Action Maps: read 2D maps into behavioural graphs for robot navigation")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "sam reads hand-drawn sketches, floor-plans and satellite images into Scene Action Maps\n\
(directed graphs of changepoints and destinations joined by navigation behaviours) and\n\
navigates with them. Tools: sam-read, sam-annotate, sam-eval, sam-synth, sam-nav, sam-model,\n\
sam-train-export, with the bundled models; static libraries, headers, CMake package and\n\
pkg-config file for building against it.")
# The project has no public contact address; localhost says so (set SAM_DEB_MAINTAINER to package for others).
set(SAM_DEB_MAINTAINER "sam developers <sam@localhost>" CACHE STRING "Maintainer field of the Debian package")
set(CPACK_PACKAGE_CONTACT "${SAM_DEB_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${SAM_DEB_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # sam_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "libopencv-dev, nlohmann-json3-dev, libexpat1-dev, libcli11-dev, libboost-graph-dev, libtorch-dev, libgdal-dev, libosmium2-dev, libeigen3-dev, libcpp-httplib-dev, pkg-config")
set(CPACK_DEBIAN_COMPRESSION_TYPE gzip)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_PACKAGE_DIRECTORY ${PROJECT_BINARY_DIR}/packages)
include(CPack)
