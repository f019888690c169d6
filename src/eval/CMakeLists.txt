anthesis_module(eval
  SOURCES distance.cpp organs.cpp traits.cpp
  PUBLIC anthesis::flower
  PRIVATE nlohmann_json::nlohmann_json)
