anthesis_module(ct
  SOURCES preprocess.cpp metric.cpp active_curve.cpp shaft.cpp organ_mask.cpp head.cpp sheet.cpp surface_descent.cpp session_index.cpp reconstruct.cpp baseline.cpp
          level_sets.cpp sheet_tracing.cpp auto_session.cpp
  PUBLIC anthesis::volume anthesis::flower
  PRIVATE TBB::tbb)
# GCC 12 reports false -Wmaybe-uninitialized inside Boost.Graph's edge iterators (a
# boost::optional) in the Boykov-Kolmogorov max-flow this file instantiates.
set_source_files_properties(baseline.cpp PROPERTIES COMPILE_OPTIONS $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
