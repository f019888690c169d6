find_package(meshoptimizer REQUIRED)
anthesis_module(core
  SOURCES mesh.cpp mesh_edges.cpp polyline.cpp bspline.cpp shapes.cpp laplacian.cpp random.cpp
          transform.cpp image.cpp file_io.cpp base64.cpp skinning.cpp simplify.cpp planar_mesh.cpp self_intersection.cpp check.cpp
  PUBLIC Eigen3::Eigen nanoflann::nanoflann
  PRIVATE PkgConfig::STB meshoptimizer::meshoptimizer CGAL::CGAL TBB::tbb)
