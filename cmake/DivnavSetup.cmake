# One place for the project's compiler settings (house style: a single setup macro).
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 99)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

# Optimised builds use -O3 (the map kernels rely on auto-vectorisation).
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O3 -g -DNDEBUG")

option(DIVNAV_WERROR "Treat warnings as errors (ON in CI and the test script)" OFF)
option(DIVNAV_NATIVE "Compile for the build machine's CPU (-march=native)" ON)
option(DIVNAV_CCACHE "Use ccache when it is installed (build folders share one cache)" ON)
find_program(DIVNAV_CCACHE_PROGRAM ccache)
if(DIVNAV_CCACHE AND DIVNAV_CCACHE_PROGRAM)
  # CCACHE_BASEDIR makes paths relative, so build folders beside each other hit the same entries.
  set(_divnav_launcher ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${CMAKE_SOURCE_DIR} ${DIVNAV_CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${_divnav_launcher})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${_divnav_launcher})
endif()
set(DIVNAV_SANITIZE "" CACHE STRING "Sanitizers: empty, 'address,undefined' or 'thread'")

add_library(divnav_options INTERFACE)
target_compile_options(divnav_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wnull-dereference
  # Bitwise-reproducible floating point: no FMA contraction behind our back, so the
  # optimised kernels can be compared exactly against their references.
  -ffp-contract=off)
if(DIVNAV_WERROR)
  target_compile_options(divnav_options INTERFACE -Werror)
endif()
if(DIVNAV_NATIVE)
  target_compile_options(divnav_options INTERFACE -march=native)
endif()
if(DIVNAV_SANITIZE)
  target_compile_options(divnav_options INTERFACE -fsanitize=${DIVNAV_SANITIZE} -fno-omit-frame-pointer
    -fno-sanitize-recover=all)
  target_link_options(divnav_options INTERFACE -fsanitize=${DIVNAV_SANITIZE})
endif()
# DIVNAV_FUZZ: libFuzzer builds of test/fuzz (clang only). Every library gets coverage
# instrumentation (fuzzer-no-link) and ASan + UBSan; the fuzz executables link libFuzzer's main.
option(DIVNAV_FUZZ "Build test/fuzz with libFuzzer + ASan + UBSan (clang; deploy/fuzz.sh)" OFF)
if(DIVNAV_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "DIVNAV_FUZZ=ON needs clang (-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++)")
  endif()
  if(DIVNAV_SANITIZE)
    message(FATAL_ERROR "DIVNAV_FUZZ=ON brings its own sanitizers: leave DIVNAV_SANITIZE empty")
  endif()
  target_compile_options(divnav_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
    -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(divnav_options INTERFACE -fsanitize=address,undefined)
endif()

# divnav_module(NAME SOURCES... DEPS...) : a library of pipeline/ or stages/ with the project's flags.
function(divnav_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_link_libraries(${name} PUBLIC divnav_options ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
endfunction()

# divnav_test(NAME SOURCES... DEPS...) : one gtest binary, tests discovered into ctest.
function(divnav_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;LABELS" ${ARGN})
  # nosan tests interpose malloc / operator new to count allocations, which sanitizer runtimes do
  # too: they are not built at all in sanitizer builds.
  if(DIVNAV_SANITIZE AND "nosan" IN_LIST ARG_LABELS)
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE divnav_options ${ARG_DEPS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_compile_definitions(${name} PRIVATE
    DIVNAV_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    DIVNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # One label per test binary: gtest_discover_tests writes PROPERTIES unquoted, so a list of labels
  # would be split into bogus properties. Labels in use: unit (default), tsan (also run under
  # TSan), nosan (not run under ASan), integration.
  set(labels unit)
  if(ARG_LABELS)
    list(LENGTH ARG_LABELS n_labels)
    if(n_labels GREATER 1)
      message(FATAL_ERROR "divnav_test(${name}): give one label, not '${ARG_LABELS}'")
    endif()
    set(labels ${ARG_LABELS})
  endif()
  # A test that hangs fails after 10 minutes (the slowest takes ~30 s, a few times that under
  # ASan) instead of holding the suite until CI's limit, and ctest names it.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${labels}" TIMEOUT 600)
  if("tsan" IN_LIST labels)
    set_property(GLOBAL APPEND PROPERTY DIVNAV_TSAN_TESTS ${name})
  endif()
endfunction()
