# OpenVDB ships a find module, not a config file; it also sets BUILD_SHARED_LIBS in this scope.
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)
anthesis_module(solid
  SOURCES inflate.cpp boolean.cpp volumetric.cpp solid.cpp
  PUBLIC anthesis::flower
  PRIVATE anthesis::eval CGAL::CGAL OpenVDB::openvdb TBB::tbb)
# GCC 12 with the sanitizers reports false -Wmaybe-uninitialized inside CGAL's kernel headers
# (boost::optional and std::pair of CGAL objects) in this file's instantiations.
set_source_files_properties(boolean.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
