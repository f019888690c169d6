find_package(GTest REQUIRED)
include(GoogleTest)

add_library(anthesis_test_main STATIC test_main.cpp)
target_link_libraries(anthesis_test_main PUBLIC GTest::gtest anthesis::core anthesis_driver_code)
target_include_directories(anthesis_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# A test that runs longer than its timeout fails; ANTHESIS_TEST_TIMEOUT (seconds) is read when
# a suite is added.
set(ANTHESIS_TEST_TIMEOUT 300)
# WITH_LONG: the suite's tests whose names hold "Long" (LongSets/..., SolidLong.*) get the
# label "long": `make test` and `make test-asan` leave them out, `make test-long` runs them.
# COST n: ctest starts the suite's tests before cheaper ones (a fresh build has no timings), so
# the slow ones do not run alone at the end of `ctest -j`.
# SHARED_UNDER_SANITIZERS suite...: under the sanitizers each of these gtest suites runs as one
# ctest test (one process), so what its tests share (a static fit) is made once, not once a test.
function(anthesis_test name)
  cmake_parse_arguments(T "WITH_LONG" "COST" "SHARED_UNDER_SANITIZERS" ${ARGN})
  # Release only: under the sanitizers the order by test number measured faster (307 s against
  # 353 s for the sanitizer ctest on a fresh clone).
  if(NOT T_COST OR ANTHESIS_SANITIZE)
    set(T_COST 0)
  endif()
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE anthesis_warnings anthesis_test_main ${T_UNPARSED_ARGUMENTS})
  target_compile_definitions(${name} PRIVATE ANTHESIS_BIN="$<TARGET_FILE:anthesis>"
                             ANTHESIS_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
                             ANTHESIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Tests that run fewer cases under the sanitizers test this (GCC and Clang name it apart).
  if(ANTHESIS_SANITIZE)
    target_compile_definitions(${name} PRIVATE ANTHESIS_SANITIZED=1)
  endif()
  set(shared_out "")
  if(ANTHESIS_SANITIZE AND T_SHARED_UNDER_SANITIZERS)
    foreach(suite ${T_SHARED_UNDER_SANITIZERS})
      add_test(NAME ${suite}.all COMMAND ${name} --gtest_filter=${suite}.*:-*Long*)
      set_tests_properties(${suite}.all PROPERTIES TIMEOUT ${ANTHESIS_TEST_TIMEOUT})
      string(APPEND shared_out ":${suite}.*")
    endforeach()
  endif()
  if(T_WITH_LONG)
    gtest_discover_tests(${name} TEST_FILTER "-*Long*${shared_out}" TEST_LIST ${name}_short DISCOVERY_TIMEOUT 60
                         PROPERTIES TIMEOUT ${ANTHESIS_TEST_TIMEOUT} COST ${T_COST})
    gtest_discover_tests(${name} TEST_FILTER "*Long*" TEST_LIST ${name}_long DISCOVERY_TIMEOUT 60
                         PROPERTIES TIMEOUT ${ANTHESIS_TEST_TIMEOUT} LABELS long)
  elseif(shared_out)
    gtest_discover_tests(${name} TEST_FILTER "-${shared_out}" DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${ANTHESIS_TEST_TIMEOUT} COST ${T_COST})
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${ANTHESIS_TEST_TIMEOUT} COST ${T_COST})
  endif()
endfunction()

anthesis_test(test_architecture)
# GCC 12 with the sanitizers reports false -Wmaybe-uninitialized inside std::regex's automaton.
set_source_files_properties(test_architecture.cpp PROPERTIES COMPILE_OPTIONS $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
anthesis_test(test_core anthesis::core)
target_sources(test_core PRIVATE test_core_shared.cpp)
target_sources(test_core PRIVATE test_core_numerics.cpp)
target_sources(test_core PRIVATE test_core_geometry.cpp)
target_sources(test_core PRIVATE test_core_deform.cpp)
anthesis_test(test_flower anthesis::flower)
anthesis_test(test_sessions anthesis::flower anthesis::synth anthesis::procedural)
anthesis_test(test_io anthesis::io)
anthesis_test(test_eval anthesis::eval anthesis::io anthesis::procedural nlohmann_json::nlohmann_json)
target_sources(test_eval PRIVATE test_eval_scans.cpp test_eval_segmentation.cpp)
add_dependencies(test_eval anthesis)
anthesis_test(test_render anthesis::render anthesis::io anthesis::procedural)
target_sources(test_render PRIVATE test_render_camera.cpp)
add_dependencies(test_render anthesis)
anthesis_test(test_procedural anthesis::procedural anthesis::eval anthesis::io nlohmann_json::nlohmann_json)
target_compile_options(test_procedural PRIVATE -Wno-dangling-else)
target_sources(test_procedural PRIVATE test_levels.cpp)
target_link_libraries(test_procedural PRIVATE anthesis::render)
anthesis_test(test_cli COST 20 anthesis::io anthesis::eval anthesis::volume nlohmann_json::nlohmann_json)
target_sources(test_cli PRIVATE test_cli_conventions.cpp)
# Its helpers share test_cli.cpp's names.
set_source_files_properties(test_cli_conventions.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
add_dependencies(test_cli anthesis)

# The Khronos glTF validator (npm gltf-validator) on what the CLI writes; skipped when the
# validator is not installed (scripts/install-deps installs it into tools/node_modules). Not in
# the sanitizer build: it checks the files, and the code that writes them runs sanitized in
# test_io and test_cli.
find_program(NODE_EXE node)
if(NODE_EXE AND NOT ANTHESIS_SANITIZE)
  add_test(NAME gltf_validator_flower
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gltf_validator_test.sh $<TARGET_FILE:anthesis> ${NODE_EXE}
                   ${PROJECT_SOURCE_DIR}/tools/gltf-validate.mjs ${CMAKE_CURRENT_BINARY_DIR}/gltf_validator)
  set_tests_properties(gltf_validator_flower PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 COST 500)
endif()
# Blender's own glTF importer, headless, on the game-ready asset, a bloom and the gardens.
if(NOT ANTHESIS_SANITIZE)
  add_test(NAME blender_import COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/blender_import_test.sh $<TARGET_FILE:anthesis>
                                       ${CMAKE_CURRENT_BINARY_DIR}/blender_import)
  set_tests_properties(blender_import PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 COST 400)
endif()
# A shard of random solids holds one wavy rose whose exact union takes 150 s alone and near
# 230 s beside another shard on two cores.
set(ANTHESIS_TEST_TIMEOUT 600)
anthesis_test(test_solid WITH_LONG anthesis::solid anthesis::procedural anthesis::structure anthesis::eval anthesis::io)
set(ANTHESIS_TEST_TIMEOUT 300)
anthesis_test(test_structure anthesis::structure anthesis::eval)
target_sources(test_structure PRIVATE test_diagram_image.cpp)
anthesis_test(test_volume anthesis::volume)
target_sources(test_volume PRIVATE test_level_set.cpp)
anthesis_test(test_fuzz anthesis_fuzz_targets)
anthesis_test(test_bounds anthesis::procedural anthesis::synth anthesis::io)
add_dependencies(test_bounds anthesis)
anthesis_test(test_threads WITH_LONG anthesis::procedural anthesis::solid anthesis::synth anthesis::io anthesis::ct anthesis::photo TBB::tbb)
anthesis_test(test_synth anthesis::synth anthesis::procedural anthesis::eval anthesis::io)
anthesis_test(test_print anthesis::io anthesis::procedural)
add_dependencies(test_print anthesis)

# The studio's server, in-process over HTTP (apps/studio).
anthesis_test(test_studio anthesis_studio anthesis::procedural anthesis::io anthesis::volume)
add_dependencies(test_studio anthesis anthesis-studio)

# The studio in a real browser: playwright-core driving Debian's Chromium (web/test). Not in the
# sanitizer build: it tests the front end, and the server's code runs under the sanitizers in
# test_studio. Skipped (77) when Chromium or the npm packages are missing.
if(NOT ANTHESIS_SANITIZE AND TARGET studio_web)
  find_program(NODE node)
  if(NODE)
    add_test(NAME studio_browser COMMAND ${NODE} ${PROJECT_SOURCE_DIR}/web/test/browser.test.mjs --studio $<TARGET_FILE:anthesis-studio>
                                         --cli $<TARGET_FILE:anthesis> --out ${CMAKE_BINARY_DIR}/studio-test)
    set_tests_properties(studio_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 COST 1000)
  endif()
endif()

# The CT pipeline (paper 000): preprocessing, metrics, active curves.
anthesis_test(test_ct WITH_LONG COST 50 anthesis::ct anthesis::synth anthesis::procedural anthesis::eval)
target_sources(test_ct PRIVATE test_ct_organs.cpp test_ct_baseline.cpp test_ct_auto.cpp test_ct_refit.cpp)
# The photo pipeline (paper 001): segmentation, partition, cone.
anthesis_test(test_photo WITH_LONG anthesis::photo anthesis::synth anthesis::procedural anthesis::io SHARED_UNDER_SANITIZERS PhotoPetalMesh)
target_sources(test_photo PRIVATE test_photo_mesh.cpp)
