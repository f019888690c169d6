anthesis_module(render
  SOURCES render.cpp
  PUBLIC anthesis::flower
  PRIVATE TBB::tbb)
