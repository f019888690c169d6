anthesis_module(structure
  SOURCES inflorescence.cpp inflorescence_presets.cpp inflorescence_types.cpp diagram_json.cpp floral_diagram.cpp sketch.cpp mapping.cpp document.cpp edits.cpp
          diagram_image.cpp
  PUBLIC anthesis::flower
  PRIVATE nlohmann_json::nlohmann_json TBB::tbb)
