# The installed tree, the CMake package, sam.pc and the Debian package (issue 13): install_test.sh
# does each step. install.prefix installs this build into scratch/install/prefix for the next two.
# Not under a sanitizer or the fuzz build: their archives need the sanitizer runtime at link
# time, which a consumer project does not pass; the plain build checks the install.
if(SAM_SANITIZE OR SAM_FUZZ)
  return()
endif()
set(SAM_INSTALL_TEST ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh)
set(SAM_INSTALL_SCRATCH ${CMAKE_BINARY_DIR}/scratch/install)
set(SAM_INSTALL_ENV "CMAKE=${CMAKE_COMMAND}" "CPACK=${CMAKE_CPACK_COMMAND}" "CXX=${CMAKE_CXX_COMPILER}")

add_test(NAME install.prefix COMMAND ${SAM_INSTALL_TEST} prefix ${CMAKE_BINARY_DIR} ${SAM_INSTALL_SCRATCH}/prefix)
set_tests_properties(install.prefix PROPERTIES FIXTURES_SETUP sam_install LABELS install TIMEOUT 300
                     ENVIRONMENT "${SAM_INSTALL_ENV}")

add_test(NAME install.consumer
         COMMAND ${SAM_INSTALL_TEST} consumer ${CMAKE_SOURCE_DIR} ${SAM_INSTALL_SCRATCH}/prefix ${SAM_INSTALL_SCRATCH}/consumer)
set_tests_properties(install.consumer PROPERTIES FIXTURES_REQUIRED sam_install LABELS install TIMEOUT 300
                     ENVIRONMENT "${SAM_INSTALL_ENV}")

# sam-read and the package's Depends on LibTorch need the LibTorch build.
if(SAM_WITH_TORCH)
  add_test(NAME install.tools COMMAND ${SAM_INSTALL_TEST} tools ${CMAKE_SOURCE_DIR} ${SAM_INSTALL_SCRATCH}/prefix)
  set_tests_properties(install.tools PROPERTIES FIXTURES_REQUIRED sam_install LABELS install TIMEOUT 300
                       ENVIRONMENT "${SAM_INSTALL_ENV}")
  add_test(NAME install.deb
           COMMAND ${SAM_INSTALL_TEST} deb ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR} ${SAM_INSTALL_SCRATCH}/deb ${PROJECT_VERSION})
  set_tests_properties(install.deb PROPERTIES LABELS install TIMEOUT 900 ENVIRONMENT "${SAM_INSTALL_ENV}")
endif()
