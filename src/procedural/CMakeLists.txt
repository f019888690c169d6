anthesis_module(procedural
  SOURCES params.cpp presets.cpp sheet.cpp shaft.cpp texture.cpp builder.cpp petal_layers.cpp assembly.cpp bloom.cpp
          garden.cpp impostor.cpp levels.cpp wind.cpp
  PUBLIC anthesis::flower
  PRIVATE anthesis::render nlohmann_json::nlohmann_json TBB::tbb)
# draw_streak_row is built for AVX2 and for the baseline (target_clones): without contraction
# both round alike, so a seed gives the same texture bytes on every processor. Without trapping
# maths (no code here reads floating-point exceptions) its selects run on whole vectors; the
# values are the same.
set_source_files_properties(texture.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-trapping-math")
