cmake_minimum_required(VERSION 3.20)
project(anthesis VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ANTHESIS_WERROR "Treat warnings as errors" ON)
option(ANTHESIS_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(ANTHESIS_BUILD_TESTS "Build the tests" ON)
option(ANTHESIS_BUILD_BENCH "Build the benchmarks" ON)
option(ANTHESIS_FUZZ "Build the libFuzzer targets (Clang only, with the sanitizers)" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# Unity builds: each target's files compiled eight to a unit, so the templates they share (Eigen,
# nlohmann::json, CLI11, the standard library) are instantiated once a unit instead of once a
# file: on two cores the Release build took 414 s instead of about 650 s, the sanitizer build 544 s
# instead of about 700 s (docs/PERFORMANCE.md, "CI"). Files with their own flags
# are compiled alone (CMake leaves them out), as is any file marked SKIP_UNITY_BUILD_INCLUSION.
# Each file's file-local names must then be unique within its target.
option(ANTHESIS_UNITY "Compile each target's files in unity units of eight" ON)
if(ANTHESIS_UNITY)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()

add_library(anthesis_warnings INTERFACE)
target_compile_options(anthesis_warnings INTERFACE -Wall -Wextra -Wpedantic
  $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local> $<$<CXX_COMPILER_ID:Clang>:-Wshadow-uncaptured-local>
  -Wnon-virtual-dtor -Wcast-align -Woverloaded-virtual
  # GCC 12 at -O3 reports false -Wrestrict/-Wstringop-overflow in std::string and vector code.
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict -Wno-stringop-overflow>
  # In a unity unit GCC takes the .cpp files after the first for headers, and warns that a
  # class there holding a file-local type has internal linkage, which is what it is meant to have.
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<BOOL:${ANTHESIS_UNITY}>>:-Wno-subobject-linkage>)
if(ANTHESIS_WERROR)
  target_compile_options(anthesis_warnings INTERFACE -Werror)
endif()
# LLVM's linker when the machine has it (scripts/deps.txt installs it): it links a test binary in
# a fifth of GNU ld's time, a third of the Release build's link time on two cores.
include(CheckLinkerFlag)
check_linker_flag(CXX -fuse-ld=lld ANTHESIS_HAVE_LLD)
if(ANTHESIS_HAVE_LLD)
  add_link_options(-fuse-ld=lld)
endif()
if(ANTHESIS_SANITIZE)
  # UndefinedBehaviorSanitizer without four checks that AddressSanitizer or the processor already
  # make, which took a third of the sanitized compile time (the photo unit: 64 s with them,
  # 43 s without; 32 s with no UBSan): null (a null dereference faults and ASan reports it with
  # its stack), object-size (ASan's bounds are exact), alignment (x86 loads misaligned data;
  # Eigen's aligned vector loads fault, and are reported, when misaligned) and pointer-overflow.
  # Every other check stays: signed overflow, shifts, bounds, enums and bools, float casts,
  # division by zero, return, unreachable, vptr.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=null,object-size,alignment,pointer-overflow -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# Code that drives the libraries rather than computes: the tests, the CLI's commands and the
# studio's routes (argument parsing, JSON, HTTP, checks). It is built with less optimisation,
# since the work it calls runs in the libraries at the build's own level: -O1 in an optimised
# build (a quarter less compile time than -O3, the same run time), -O0 under the sanitizers
# (half the compile time of -O1, and the checks see more). GCC at -O1 reports false
# -Wmaybe-uninitialized in Eigen.
add_library(anthesis_driver_code INTERFACE)
if(ANTHESIS_SANITIZE)
  target_compile_options(anthesis_driver_code INTERFACE -O0)
else()
  target_compile_options(anthesis_driver_code INTERFACE $<$<CONFIG:Release,RelWithDebInfo,MinSizeRel>:-O1>
                         $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
endif()
if(ANTHESIS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ANTHESIS_FUZZ needs Clang (libFuzzer): configure with CXX=clang++ CC=clang")
  endif()
  # Coverage for libFuzzer in the readers (fuzz/coverage.txt); only the fuzz targets link its
  # driver, so the tests of this build are plain sanitizer tests.
  add_compile_options(-fsanitize=fuzzer-no-link -fsanitize-coverage-allowlist=${PROJECT_SOURCE_DIR}/fuzz/coverage.txt)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(embree 3 REQUIRED)
find_package(nanoflann REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(CGAL REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

# One static library a module; the link graph enforces DESIGN.md's one-way dependencies.
function(anthesis_module name)
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(anthesis_${name} STATIC ${M_SOURCES})
  add_library(anthesis::${name} ALIAS anthesis_${name})
  target_include_directories(anthesis_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(anthesis_${name} PUBLIC ${M_PUBLIC} PRIVATE anthesis_warnings ${M_PRIVATE})
endfunction()

add_subdirectory(src/core)
add_subdirectory(src/flower)
add_subdirectory(src/io)
add_subdirectory(src/eval)
add_subdirectory(src/render)
add_subdirectory(src/procedural)
add_subdirectory(src/structure)
add_subdirectory(src/solid)
add_subdirectory(src/volume)
add_subdirectory(src/synth)
add_subdirectory(src/ct)
add_subdirectory(src/photo)
add_subdirectory(apps/anthesis)
add_subdirectory(apps/studio)

if(ANTHESIS_BUILD_TESTS)
  enable_testing()
endif()
add_subdirectory(fuzz)  # after enable_testing: it adds the fuzz runs to ctest
if(ANTHESIS_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(ANTHESIS_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
