anthesis_module(solid
  SOURCES inflate.cpp boolean.cpp cleanup.cpp volumetric.cpp pieces.cpp joins.cpp repair.cpp solid.cpp labels.cpp
  PUBLIC anthesis::flower
  PRIVATE anthesis::volume CGAL::CGAL TBB::tbb)
# GCC 12 with the sanitizers reports false -Wmaybe-uninitialized inside CGAL's kernel headers
# (boost::optional and std::pair of CGAL objects) in this file's instantiations.
set_source_files_properties(boolean.cpp cleanup.cpp PROPERTIES COMPILE_OPTIONS $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
