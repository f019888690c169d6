anthesis_module(eval
  SOURCES distance.cpp organs.cpp traits.cpp segmentation.cpp
  PUBLIC anthesis::flower anthesis::volume
  PRIVATE nlohmann_json::nlohmann_json)
