anthesis_module(render
  SOURCES render.cpp raycast.cpp
  PUBLIC anthesis::flower
  PRIVATE embree TBB::tbb)
