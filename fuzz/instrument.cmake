# Included by the top-level CMakeLists.txt before lib/ when SAM_FUZZ is ON: the libFuzzer
# targets need the libraries they link instrumented for coverage (fuzzer-no-link) and built
# with the same sanitizers, or the fuzzer sees nothing inside them.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "SAM_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
endif()
if(SAM_WITH_TORCH)
  message(FATAL_ERROR "SAM_FUZZ builds the stages without LibTorch: add -DSAM_WITH_TORCH=OFF")
endif()
if(SAM_SANITIZE)
  message(FATAL_ERROR "SAM_FUZZ sets its own sanitizers (address,undefined): leave SAM_SANITIZE empty")
endif()
# Undefined behaviour aborts, so that libFuzzer records it as a crash instead of a log line.
# nonnull-attribute and signed-integer-overflow stay recoverable only because UBSan's
# suppressions (fuzz/ubsan.supp: two in libosmium) apply to recoverable checks alone;
# eval/fuzz.sh sets halt_on_error=1, so that they abort too where not suppressed.
add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                    -fsanitize-recover=nonnull-attribute,signed-integer-overflow -fno-omit-frame-pointer)
add_link_options(-fsanitize=address,undefined)
