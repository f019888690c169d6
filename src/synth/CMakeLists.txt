# OpenVDB ships a find module, not a config file; it also sets BUILD_SHARED_LIBS in this scope.
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)
anthesis_module(synth
  SOURCES ct.cpp contact.cpp photo.cpp scan.cpp
  PUBLIC anthesis::flower anthesis::volume anthesis::render
  PRIVATE OpenVDB::openvdb TBB::tbb nlohmann_json::nlohmann_json)
