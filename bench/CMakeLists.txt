add_executable(anthesis_bench bench_main.cpp bench_ct.cpp bench_photo.cpp)
target_link_libraries(anthesis_bench PRIVATE anthesis_warnings anthesis::procedural anthesis::io anthesis::eval
  anthesis::render anthesis::solid anthesis::structure anthesis::volume anthesis::synth anthesis::ct anthesis::photo TBB::tbb benchmark::benchmark)
