# tapsim_cc_library(NAME SRCS ... HDRS ... DEPS ... PRIVATE_DEPS ...)
#   DEPS are what the library's public headers need (PUBLIC); PRIVATE_DEPS
#   only its sources, so that no target gets a dependency it did not ask for.
# tapsim_cc_header_library(NAME HDRS ... DEPS ...)
#   a header-only (INTERFACE) library.
# tapsim_cc_test(NAME SRCS ... DEPS ... [LABEL unit|integration|physics])
#   registered with CTest through gtest_discover_tests (PRE_TEST: the test
#   binaries are listed when ctest runs, not at build time); label defaults
#   to unit. Unit-test targets are collected in the global property
#   TAPSIM_UNIT_TESTS (the `unit_tests` target builds just them).
# Every target gets the project's warning flags and, with TAPSIM_SANITIZE, ASan + UBSan.

set(TAPSIM_WARNINGS -Wall -Wextra -Wpedantic -Wshadow=local -Wno-unused-parameter)
set(TAPSIM_SANITIZER_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)

function(tapsim_apply_flags target)
  target_compile_options(${target} PRIVATE ${TAPSIM_WARNINGS})
  if(TAPSIM_SANITIZE)
    target_compile_options(${target} PRIVATE ${TAPSIM_SANITIZER_FLAGS})
    target_link_options(${target} PRIVATE ${TAPSIM_SANITIZER_FLAGS})
  endif()
endfunction()

function(tapsim_cc_library)
  cmake_parse_arguments(T "" "NAME" "SRCS;HDRS;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${T_NAME} STATIC ${T_SRCS} ${T_HDRS})
  target_include_directories(${T_NAME} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${T_NAME} PUBLIC ${T_DEPS} PRIVATE ${T_PRIVATE_DEPS})
  tapsim_apply_flags(${T_NAME})
endfunction()

function(tapsim_cc_header_library)
  cmake_parse_arguments(T "" "NAME" "HDRS;DEPS" ${ARGN})
  add_library(${T_NAME} INTERFACE ${T_HDRS})
  target_include_directories(${T_NAME} INTERFACE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${T_NAME} INTERFACE ${T_DEPS})
endfunction()

function(tapsim_cc_test)
  cmake_parse_arguments(T "" "NAME;LABEL" "SRCS;DEPS" ${ARGN})
  if(NOT T_LABEL)
    set(T_LABEL unit)
  endif()
  add_executable(${T_NAME} ${T_SRCS})
  target_link_libraries(${T_NAME} PRIVATE ${T_DEPS} GTest::gmock GTest::gtest_main)
  tapsim_apply_flags(${T_NAME})
  gtest_discover_tests(${T_NAME} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS ${T_LABEL})
  if(T_LABEL STREQUAL "unit")
    set_property(GLOBAL APPEND PROPERTY TAPSIM_UNIT_TESTS ${T_NAME})
  endif()
endfunction()
