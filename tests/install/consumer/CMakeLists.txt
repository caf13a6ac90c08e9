# A program built against the installed sam (tests/install/install_test.sh): find_package(Sam)
# and Sam::io alone, no C++ standard set here, no LibTorch, GDAL or libosmium found.
cmake_minimum_required(VERSION 3.25)
project(sam_consumer LANGUAGES CXX)

find_package(Sam 0.1 REQUIRED)
foreach(t torch GDAL::GDAL Osmium::Osmium)
  if(TARGET ${t})
    message(FATAL_ERROR "find_package(Sam) brought ${t}: the core package must not need it")
  endif()
endforeach()

add_executable(sam_consumer main.cpp)
target_link_libraries(sam_consumer PRIVATE Sam::io)
