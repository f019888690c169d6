find_package(meshoptimizer REQUIRED)
# The optimisers of optimize.cpp (docs/NOTES.md, "Numerics"); it brings glog and gflags.
find_package(Ceres REQUIRED)
# zlib: a PNG's data is inflated to its header's size before stb decodes it (png_check.cpp).
find_package(ZLIB REQUIRED)
anthesis_module(core
  SOURCES mesh.cpp mesh_edges.cpp polyline.cpp bspline.cpp shapes.cpp laplacian.cpp random.cpp
          transform.cpp image.cpp png_check.cpp file_io.cpp base64.cpp skinning.cpp simplify.cpp planar_mesh.cpp self_intersection.cpp check.cpp
          progress.cpp camera.cpp raycast.cpp topology.cpp wall_thickness.cpp
          json_reader.cpp
          graph.cpp sparse_solve.cpp optimize.cpp rigid_fit.cpp
          curve_fit.cpp nurbs.cpp point_cloud.cpp sampling.cpp closest_point.cpp mean_value_deform.cpp
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE nanoflann::nanoflann PkgConfig::STB meshoptimizer::meshoptimizer CGAL::CGAL TBB::tbb embree Ceres::ceres ZLIB::ZLIB)
