#include "render/camera.h"

#include <gtest/gtest.h>

#include <numbers>

#include "render/error.h"

namespace mrsim::render {
namespace {

Eigen::Vector2d Pixel(const Camera& c, int w, int h, const Eigen::Vector3d& p) {
  Eigen::Vector2d uv(-1, -1);
  EXPECT_TRUE(ProjectToPixel(c, w, h, p, &uv));
  return uv;
}

TEST(Camera, TopDownMapsTheRectangleOntoTheImage) {
  const Camera c = TopDownCamera(Eigen::AlignedBox2d(Eigen::Vector2d(-1, -2), Eigen::Vector2d(3, 2)));
  // 4 m x 4 m onto 400 x 400: +x right, +y up, 100 px per metre.
  EXPECT_TRUE(Pixel(c, 400, 400, {-1, 2, 0}).isApprox(Eigen::Vector2d(0, 0), 1e-9));
  EXPECT_TRUE(Pixel(c, 400, 400, {3, -2, 0.7}).isApprox(Eigen::Vector2d(400, 400), 1e-9));
  EXPECT_TRUE(Pixel(c, 400, 400, {1, 0, 0}).isApprox(Eigen::Vector2d(200, 200), 1e-9));
  EXPECT_NEAR(MetresPerPixel(c, 400, 400), 0.01, 1e-12);
}

TEST(Camera, TopDownKeepsPixelsSquareOnAWideImage) {
  const Camera c = TopDownCamera(Eigen::AlignedBox2d(Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, 1)));
  // 2 m tall onto 200 px; the 400 px width shows 4 m.
  EXPECT_TRUE(Pixel(c, 400, 200, {-1, 1, 0}).isApprox(Eigen::Vector2d(100, 0), 1e-9));
  EXPECT_TRUE(Pixel(c, 400, 200, {1, -1, 0}).isApprox(Eigen::Vector2d(300, 200), 1e-9));
}

TEST(Camera, TopDownMarginGrowsEveryBorder) {
  const Camera c = TopDownCamera(Eigen::AlignedBox2d(Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 1)), 0.1);
  EXPECT_TRUE(Pixel(c, 120, 120, {0, 1, 0}).isApprox(Eigen::Vector2d(10, 10), 1e-9));
}

TEST(Camera, LookAtPutsTheTargetInTheCentreAndUpIsUp) {
  const Camera c = LookAtCamera({-3, 0, 1}, {0, 0, 1});
  EXPECT_TRUE(Pixel(c, 640, 480, {0, 0, 1}).isApprox(Eigen::Vector2d(320, 240), 1e-9));
  const Eigen::Vector2d above = Pixel(c, 640, 480, {0, 0, 2});
  EXPECT_LT(above.y(), 240);
  // Looking along +x, +y (world left) is on the image's left.
  EXPECT_LT(Pixel(c, 640, 480, {0, 1, 1}).x(), 320);
  Eigen::Vector2d uv;
  EXPECT_FALSE(ProjectToPixel(c, 640, 480, {-5, 0, 1}, &uv));  // behind
}

TEST(Camera, PerspectiveFieldOfViewSpansTheImageHeight) {
  const double fov = 0.8;
  const Camera c = LookAtCamera({0, 0, 0}, {1, 0, 0}, fov);
  const Eigen::Vector2d top = Pixel(c, 300, 200, {1, 0, std::tan(fov / 2)});
  EXPECT_NEAR(top.y(), 0, 1e-9);
}

TEST(Camera, BodyCameraLooksAlongBodyX) {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.linear() = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_WB.translation() = Eigen::Vector3d(1, 1, 1);
  const Camera c = BodyCamera(X_WB, Eigen::Isometry3d::Identity());
  // Body x is world +y: a point 2 m along it is in the image centre.
  EXPECT_TRUE(Pixel(c, 200, 100, {1, 3, 1}).isApprox(Eigen::Vector2d(100, 50), 1e-9));
  // Pitched down by 30 degrees (Ry(+30 deg) tips +x towards -z).
  const Camera down = BodyCamera(X_WB, Eigen::Isometry3d(Eigen::AngleAxisd(std::numbers::pi / 6, Eigen::Vector3d::UnitY())));
  EXPECT_TRUE(Pixel(down, 200, 100, {1, 1 + std::cos(std::numbers::pi / 6), 1 - std::sin(std::numbers::pi / 6)})
                  .isApprox(Eigen::Vector2d(100, 50), 1e-9));
}

TEST(Camera, OverviewFitsAllCorners) {
  const Eigen::AlignedBox3d box(Eigen::Vector3d(-1.5, -1, 0), Eigen::Vector3d(1.5, 1, 0.8));
  for (double aspect : {0.5, 4.0 / 3.0, 2.5}) {
    const Camera c = OverviewCamera(box, aspect);
    const int h = 400, w = static_cast<int>(h * aspect);
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector2d uv = Pixel(c, w, h, box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k)));
      EXPECT_GE(uv.x(), 0);
      EXPECT_LE(uv.x(), w);
      EXPECT_GE(uv.y(), 0);
      EXPECT_LE(uv.y(), h);
    }
  }
}

TEST(Camera, RejectsDegenerateInput) {
  EXPECT_THROW(TopDownCamera(Eigen::AlignedBox2d(Eigen::Vector2d(0, 0), Eigen::Vector2d(0, 1))), RenderError);
  EXPECT_THROW(LookAtCamera({0, 0, 0}, {0, 0, 0}), RenderError);
  EXPECT_THROW(LookAtCamera({0, 0, 0}, {0, 0, -1}), RenderError);  // up parallel to view
  EXPECT_THROW(LookAtCamera({0, 0, std::nan("")}, {1, 0, 0}), RenderError);
}

}  // namespace
}  // namespace mrsim::render
