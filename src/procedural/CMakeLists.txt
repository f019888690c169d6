anthesis_module(procedural
  SOURCES sheet.cpp shaft.cpp petal_texture.cpp assembly.cpp
  PUBLIC anthesis::flower)
