anthesis_module(solid
  SOURCES inflate.cpp boolean.cpp cleanup.cpp volumetric.cpp pieces.cpp joins.cpp repair.cpp solid.cpp labels.cpp
  PUBLIC anthesis::flower
  PRIVATE anthesis::volume CGAL::CGAL TBB::tbb)
# GCC 12 with the sanitizers reports false -Wmaybe-uninitialized inside CGAL's kernel headers
# (boost::optional and std::pair of CGAL objects) in this file's instantiations.
set_source_files_properties(boolean.cpp cleanup.cpp PROPERTIES COMPILE_OPTIONS $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
# Under the sanitizers, the two files that instantiate CGAL's corefinement, self-intersection
# repair and edge-collapse templates are built without them: CGAL's own code is most of what
# they hold and of what the solid tests run (a third of the sanitizer build's compile time and a
# quarter of its test time). The meshes they are handed and hand back are made and read by
# checked code on both sides.
if(ANTHESIS_SANITIZE)
  set_property(SOURCE boolean.cpp cleanup.cpp APPEND PROPERTY COMPILE_OPTIONS -fno-sanitize=address,undefined)
endif()
