anthesis_module(ct
  SOURCES preprocess.cpp metric.cpp active_curve.cpp shaft.cpp organ_mask.cpp head.cpp sheet.cpp surface_descent.cpp reconstruct.cpp
  PUBLIC anthesis::volume anthesis::flower
  PRIVATE TBB::tbb)
