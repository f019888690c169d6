anthesis_module(flower
  SOURCES organ.cpp plant.cpp animation.cpp plant_json.cpp recognise.cpp scene.cpp session.cpp
  PUBLIC anthesis::core
  PRIVATE nlohmann_json::nlohmann_json)
