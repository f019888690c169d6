#include "eval/distance.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/error.h"

namespace anthesis::eval {

double point_triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  return (p - core::closest_point_on_triangle(p, a, b, c).point).norm();
}

namespace {
OneSided one_sided(const SurfaceSamples& from, const SurfaceDistance& to) {
  // Distances in parallel, sums in order: the same figures whatever the thread count.
  const std::vector<double> d = to.distances(from.points);
  double sum = 0, sum2 = 0, max = 0;
  for (const double x : d) {
    sum += x;
    sum2 += x * x;
    max = std::max(max, x);
  }
  const double n = static_cast<double>(d.size());
  return {sum / n, std::sqrt(sum2 / n), max};
}
}  // namespace

const core::OptionTable<DistanceOptions>& distance_option_table() {
  using O = DistanceOptions;
  static const core::OptionTable<O> table = {
      {"samples", &O::samples, 1, 1e8, "", "Points sampled on each surface"},
      {"seed", &O::seed, 0, 0, "", "Sampling seed"},
  };
  return table;
}

DistanceReport compare_meshes(const core::TriangleMesh& truth, const core::TriangleMesh& other, const DistanceOptions& opt) {
  if (truth.empty()) throw InputError("compare: the truth mesh has no triangles");
  if (other.empty()) throw InputError("compare: the other mesh has no triangles");
  core::check_options(opt, distance_option_table(), "compare: ");
  truth.check("truth mesh");
  other.check("other mesh");
  core::Random rng_t(opt.seed, 1), rng_o(opt.seed, 2);
  const SurfaceSamples st = sample_surface(truth, opt.samples, rng_t);
  const SurfaceSamples so = sample_surface(other, opt.samples, rng_o);
  const SurfaceDistance dt(truth), dother(other);
  DistanceReport r;
  r.truth_to_other = one_sided(st, dother);
  r.other_to_truth = one_sided(so, dt);
  r.chamfer = 0.5 * (r.truth_to_other.mean + r.other_to_truth.mean);
  r.hausdorff = std::max(r.truth_to_other.max, r.other_to_truth.max);
  const core::Bounds b = truth.bounds();
  r.truth_diagonal = b.diagonal();
  r.truth_max_extent = b.max_extent();
  r.samples = opt.samples;
  return r;
}

std::string distance_report_json(const DistanceReport& r) {
  auto side = [](const OneSided& s) { return nlohmann::json{{"mean", s.mean}, {"rms", s.rms}, {"max", s.max}}; };
  nlohmann::ordered_json j = {{"chamfer", r.chamfer},
                              {"hausdorff", r.hausdorff},
                              {"chamfer_by_diagonal", r.chamfer_by_diagonal()},
                              {"hausdorff_by_diagonal", r.hausdorff_by_diagonal()},
                              {"chamfer_unit_cube", r.chamfer_unit_cube()},
                              {"hausdorff_unit_cube", r.hausdorff_unit_cube()},
                              {"truth_diagonal", r.truth_diagonal},
                              {"truth_max_extent", r.truth_max_extent},
                              {"samples", r.samples},
                              {"truth_to_other", side(r.truth_to_other)},
                              {"other_to_truth", side(r.other_to_truth)}};
  return j.dump(2) + "\n";
}

}  // namespace anthesis::eval
