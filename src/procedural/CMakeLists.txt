anthesis_module(procedural
  SOURCES params.cpp presets.cpp sheet.cpp shaft.cpp texture.cpp assembly.cpp garden.cpp
  PUBLIC anthesis::flower
  PRIVATE nlohmann_json::nlohmann_json TBB::tbb)
