anthesis_module(ct
  SOURCES preprocess.cpp metric.cpp active_curve.cpp
  PUBLIC anthesis::volume
  PRIVATE TBB::tbb)
