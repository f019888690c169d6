// The floral diagram drawn as a botanist's plan: a symbol for every member at its azimuth.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/error.h"
#include "structure/diagram_image.h"

using namespace anthesis;

namespace {
/// The pixel of the plan at diagram radius `r` (the image's half width is 1) and azimuth `a`
/// (radians, 0 at the top, clockwise), as sRGB in [0,1].
core::Vec3 at(const core::Image& img, double r, double a) {
  const double h = 0.5 * img.width;
  const int x = static_cast<int>(h + r * h * std::sin(a)), y = static_cast<int>(h - r * h * std::cos(a));
  const uint8_t* p = img.pixel(x, y);
  return core::Vec3(p[0], p[1], p[2]) / 255.0;
}
bool near(const core::Vec3& a, const core::Vec3& b) { return (a - b).cwiseAbs().maxCoeff() < 0.08; }
}  // namespace

TEST(DiagramImage, EveryMemberIsASymbolAtItsAzimuth) {
  structure::FloralDiagram d;  // six petals, six stamens between them (rotated 30 degrees)
  d.whorls.insert(d.whorls.begin(), structure::Whorl{flower::OrganKind::Sepal, 0.004, 0.02, 0.0, -10.0, 5, {}});
  const core::Image img = structure::draw_floral_diagram(d, 512);
  ASSERT_EQ(img.width, 512);
  const core::Vec3 ground(0.97, 0.97, 0.95), petal(0.78, 0.25, 0.45), stamen(0.80, 0.55, 0.08), sepal(0.18, 0.42, 0.16);
  // Rings from the outside in: sepals at 0.80, petals at 0.57, stamens at 0.34. Azimuths follow
  // the diagram's layout: the first member of each ring at its rotation, the rest evenly.
  const double pi = std::numbers::pi;
  // Count the symbols round each ring: runs of ink (anything but the ground) along the circle.
  const auto runs = [&](double r) {
    int n = 0;
    for (int k = 0; k < 720; ++k) {
      const double a = 2.0 * pi * k / 720.0, before = 2.0 * pi * (k - 1) / 720.0;
      n += !near(at(img, r, a), ground) && near(at(img, r, before), ground);
    }
    return n;
  };
  const int petals = runs(0.57), stamens = runs(0.34), sepals = runs(0.80);
  // And each ring's symbols are of its own colour.
  int petal_ink = 0, stamen_ink = 0, sepal_ink = 0;
  for (int k = 0; k < 720; ++k) {
    const double a = 2.0 * pi * k / 720.0;
    petal_ink += near(at(img, 0.57, a), petal);
    stamen_ink += near(at(img, 0.34, a), stamen);
    sepal_ink += near(at(img, 0.80, a), sepal);
  }
  EXPECT_GT(petal_ink, 200);
  EXPECT_GT(stamen_ink, 20);
  EXPECT_GT(sepal_ink, 200);
  EXPECT_EQ(petals, 6);   // six separate crescents round the ring
  EXPECT_EQ(stamens, 6);  // and six anthers (each of two touching lobes, one run)
  EXPECT_EQ(sepals, 5);   // five keeled crescents
  // Outside the rings and between them: the ground.
  EXPECT_TRUE(near(at(img, 0.97, 1.0), ground));
  EXPECT_TRUE(near(at(img, 0.455, 0.3), ground));
  // The mother axis is marked at the top.
  EXPECT_FALSE(near(at(img, 0.93 + 0.035, 0.0), ground));
  EXPECT_THROW((void)structure::draw_floral_diagram(d, 10), InputError);
}
