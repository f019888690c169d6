#pragma once
/// A kd-tree over 3D points (nanoflann) for nearest-neighbour and radius queries. nanoflann is
/// header-only and light; this header is for the .cpp files that search points.
#include <vector>

#include <nanoflann.hpp>

#include "core/types.h"

namespace anthesis::core {

/// nanoflann's view of a vector of points.
struct PointCloudAdaptor {
  std::vector<Vec3> pts;
  size_t kdtree_get_point_count() const { return pts.size(); }
  double kdtree_get_pt(size_t i, size_t d) const { return pts[i][static_cast<int>(d)]; }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};

/// Build with `PointKdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
/// tree.buildIndex();`; indices are `unsigned`.
using PointKdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointCloudAdaptor>, PointCloudAdaptor, 3, unsigned>;

}  // namespace anthesis::core
