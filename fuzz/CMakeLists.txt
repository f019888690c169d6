# The readers as fuzz targets (targets.cpp) with seeds from Anthesis's own writers (seeds.cpp).
# tests/test_fuzz.cpp replays the seeds and the regression corpus (fuzz/corpus) in every build;
# the sanitizer build (ANTHESIS_FUZZ, Clang) also links one libFuzzer driver a target, and
# ctest runs each over its corpus for a few seconds (`make fuzz` runs them longer).
add_library(anthesis_fuzz_targets STATIC targets.cpp seeds.cpp)
target_include_directories(anthesis_fuzz_targets PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(anthesis_fuzz_targets PUBLIC anthesis::core
  PRIVATE anthesis_warnings anthesis::flower anthesis::io anthesis::procedural anthesis::structure anthesis::volume)

if(ANTHESIS_FUZZ)
  add_executable(anthesis_fuzz_seeds write_seeds.cpp)
  target_link_libraries(anthesis_fuzz_seeds PRIVATE anthesis_warnings anthesis_fuzz_targets)
  # One driver; each target is a link to it named fuzz_TARGET, which the driver reads.
  add_executable(fuzz_readers fuzz_main.cpp)
  target_link_libraries(fuzz_readers PRIVATE anthesis_warnings anthesis_fuzz_targets)
  target_link_options(fuzz_readers PRIVATE -fsanitize=fuzzer)
  set(ANTHESIS_FUZZ_LARGE_SEEDS obj plant_json threemf)
  foreach(t plant_json sketch_json floral_json inflorescence_json params_json ct_session photo_session scan_session
            gltf obj ply stl threemf nrrd nifti metaimage vtk raw_sidecar tiff image)
    add_custom_command(TARGET fuzz_readers POST_BUILD
                       COMMAND ${CMAKE_COMMAND} -E create_symlink fuzz_readers $<TARGET_FILE_DIR:fuzz_readers>/fuzz_${t})
    if(ANTHESIS_BUILD_TESTS)
      # Replays the seeds and the regression corpus, then mutates 1000 inputs from a fixed seed;
      # 200 for the readers whose seeds are whole flowers of 100-500 kB (20-30 ms an input under
      # the sanitizers). `make fuzz` runs every target for a minute.
      set(runs 1000)
      if(t IN_LIST ANTHESIS_FUZZ_LARGE_SEEDS)
        set(runs 200)
      endif()
      add_test(NAME fuzz_${t}
               COMMAND ${PROJECT_SOURCE_DIR}/scripts/fuzz --bin $<TARGET_FILE_DIR:fuzz_readers> --work ${CMAKE_CURRENT_BINARY_DIR}/work
                       --runs ${runs} ${t})
      set_tests_properties(fuzz_${t} PROPERTIES TIMEOUT 240)
    endif()
  endforeach()
endif()
