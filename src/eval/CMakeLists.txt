anthesis_module(eval
  SOURCES distance.cpp topology.cpp self_intersection.cpp
  PUBLIC anthesis::flower
  PRIVATE nanoflann::nanoflann CGAL::CGAL TBB::tbb nlohmann_json::nlohmann_json)
