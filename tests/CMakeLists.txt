find_package(GTest REQUIRED)
include(GoogleTest)

add_library(anthesis_test_main STATIC test_main.cpp)
target_link_libraries(anthesis_test_main PUBLIC GTest::gtest anthesis::core)
target_include_directories(anthesis_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# A test that runs longer than its timeout fails; ANTHESIS_TEST_TIMEOUT (seconds) is read when
# a suite is added.
set(ANTHESIS_TEST_TIMEOUT 300)
function(anthesis_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE anthesis_warnings anthesis_test_main ${ARGN})
  target_compile_definitions(${name} PRIVATE ANTHESIS_BIN="$<TARGET_FILE:anthesis>"
                             ANTHESIS_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
                             ANTHESIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${ANTHESIS_TEST_TIMEOUT})
endfunction()

anthesis_test(test_architecture)
# GCC 12 with the sanitizers reports false -Wmaybe-uninitialized inside std::regex's automaton.
set_source_files_properties(test_architecture.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
anthesis_test(test_core anthesis::core)
target_sources(test_core PRIVATE test_core_shared.cpp)
target_sources(test_core PRIVATE test_core_numerics.cpp)
target_sources(test_core PRIVATE test_core_geometry.cpp)
anthesis_test(test_flower anthesis::flower)
anthesis_test(test_sessions anthesis::flower anthesis::synth anthesis::procedural)
anthesis_test(test_io anthesis::io)
anthesis_test(test_eval anthesis::eval anthesis::io anthesis::procedural nlohmann_json::nlohmann_json)
anthesis_test(test_render anthesis::render anthesis::io)
anthesis_test(test_procedural anthesis::procedural anthesis::eval anthesis::io)
target_compile_options(test_procedural PRIVATE -Wno-dangling-else)
anthesis_test(test_cli anthesis::io anthesis::eval anthesis::volume nlohmann_json::nlohmann_json)
add_dependencies(test_cli anthesis)

# The Khronos glTF validator (npm gltf-validator) on what the CLI writes; skipped when the
# validator is not installed (scripts/install-deps installs it into tools/node_modules).
find_program(NODE_EXE node)
if(NODE_EXE)
  add_test(NAME gltf_validator_flower
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gltf_validator_test.sh $<TARGET_FILE:anthesis> ${NODE_EXE}
                   ${PROJECT_SOURCE_DIR}/tools/gltf-validate.mjs ${CMAKE_CURRENT_BINARY_DIR}/gltf_validator)
  set_tests_properties(gltf_validator_flower PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()
# A shard of random solids holds one wavy rose whose exact union takes 150 s alone and near
# 230 s beside another shard on two cores.
set(ANTHESIS_TEST_TIMEOUT 600)
anthesis_test(test_solid anthesis::solid anthesis::procedural anthesis::structure anthesis::eval anthesis::io)
set(ANTHESIS_TEST_TIMEOUT 300)
anthesis_test(test_structure anthesis::structure anthesis::eval)
anthesis_test(test_volume anthesis::volume)
target_sources(test_volume PRIVATE test_level_set.cpp)
anthesis_test(test_synth anthesis::synth anthesis::procedural anthesis::eval anthesis::io)
