anthesis_module(synth
  SOURCES ct.cpp contact.cpp photo.cpp scan.cpp
  PUBLIC anthesis::flower anthesis::volume anthesis::render
  PRIVATE TBB::tbb nlohmann_json::nlohmann_json)
