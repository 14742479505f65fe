// Refining a grasp on its object's mask (issue 12, past the paper): the closing direction from the
// mask's second moments, and the centre moved to the middle of the object's chord.
#include "graspkit/core/grasp_refinement.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>

#include "error_of.h"
#include "graspkit/core/angles.h"

namespace graspkit {
namespace {

// A bar (a rectangle) of `len` × `wid` px centred on (cx, cy), its long axis at `axis_deg` counter-
// clockwise on screen: direction (cos, −sin) in image pixels (y down).
struct Bar {
  double cx, cy, len, wid, axis_deg;
  Eigen::Vector2d Along() const { return {std::cos(DegToRad(axis_deg)), -std::sin(DegToRad(axis_deg))}; }
  // Across the long axis in image pixels (Along() turned +90° in pixel space).
  Eigen::Vector2d Across() const { return {-Along().y(), Along().x()}; }
  double AlongOf(double u, double v) const { return (u - cx) * Along().x() + (v - cy) * Along().y(); }
  double AcrossOf(double u, double v) const { return (u - cx) * Across().x() + (v - cy) * Across().y(); }
  bool Contains(double u, double v) const {
    return std::abs(AlongOf(u, v)) <= 0.5 * len && std::abs(AcrossOf(u, v)) <= 0.5 * wid;
  }
  // Its closing direction in Grasp's convention: the long axis turned 90°, wrapped.
  double ClosingRad() const { return WrapHalfPi(DegToRad(axis_deg + 90.0)); }
};

// The moments of the integer pixels whose centres lie in `inside`, over a 400 × 400 image.
template <typename F>
PixelMoments Rasterise(F&& inside) {
  PixelMoments m;
  for (int v = 0; v < 400; ++v) {
    for (int u = 0; u < 400; ++u) {
      if (inside(u, v)) m.Add(u, v);
    }
  }
  return m;
}

PixelMoments BarMoments(const Bar& b) {
  return Rasterise([&b](double u, double v) { return b.Contains(u, v); });
}

double ClosingErrorDeg(const std::optional<double>& got_rad, double want_rad) {
  return got_rad ? RadToDeg(GraspAngleDistance(*got_rad, want_rad)) : std::numeric_limits<double>::infinity();
}

void ExpectSameGrasp(const Grasp& got, const Grasp& want) {
  EXPECT_DOUBLE_EQ(got.x, want.x);
  EXPECT_DOUBLE_EQ(got.y, want.y);
  EXPECT_DOUBLE_EQ(got.w, want.w);
  EXPECT_DOUBLE_EQ(got.h, want.h);
  EXPECT_DOUBLE_EQ(got.theta, want.theta);
  EXPECT_DOUBLE_EQ(got.score, want.score);
}

TEST(PixelMoments, TheClosingAngleOfARasterisedBarIsAcrossItsLongAxis) {
  // Centres a quarter pixel off the grid, so that no pixel centre lies on an edge (where rounding
  // in cos 90° would tip it in on one side of the bar and out on the other).
  // Horizontal: closing vertically, ±90°, which wraps to −90°.
  const std::optional<double> horizontal = BarMoments({200.25, 199.75, 120, 16, 0.0}).ClosingAngle();
  ASSERT_TRUE(horizontal.has_value());
  EXPECT_NEAR(ClosingErrorDeg(horizontal, DegToRad(-90.0)), 0.0, 0.5) << RadToDeg(*horizontal);
  EXPECT_GE(*horizontal, -kPi / 2);
  EXPECT_LT(*horizontal, kPi / 2);
  // Vertical: closing horizontally, 0°.
  const std::optional<double> vertical = BarMoments({200.25, 199.75, 120, 16, 90.0}).ClosingAngle();
  ASSERT_TRUE(vertical.has_value());
  EXPECT_NEAR(RadToDeg(*vertical), 0.0, 0.5);
  // Up-right at +30° on screen: closing at 120°, i.e. −60°; down-right at −30°: closing at 60°.
  const std::optional<double> up = BarMoments({200.25, 199.75, 120, 16, 30.0}).ClosingAngle();
  ASSERT_TRUE(up.has_value());
  EXPECT_NEAR(RadToDeg(*up), -60.0, 0.5);
  const std::optional<double> down = BarMoments({200.25, 199.75, 120, 16, -30.0}).ClosingAngle();
  ASSERT_TRUE(down.has_value());
  EXPECT_NEAR(RadToDeg(*down), 60.0, 0.5);
  // Near-vertical at 89°: closing at 179°, i.e. −1°.
  const std::optional<double> steep = BarMoments({200.25, 199.75, 120, 16, 89.0}).ClosingAngle();
  ASSERT_TRUE(steep.has_value());
  EXPECT_NEAR(RadToDeg(*steep), -1.0, 0.5);
  // Either side of the ±90° wrap: a bar at −1° closes at 89°, one at +1° at 91°, i.e. −89°.
  const std::optional<double> below = BarMoments({200.25, 199.75, 120, 16, -1.0}).ClosingAngle();
  ASSERT_TRUE(below.has_value());
  EXPECT_NEAR(RadToDeg(*below), 89.0, 0.5);
  const std::optional<double> above = BarMoments({200.25, 199.75, 120, 16, 1.0}).ClosingAngle();
  ASSERT_TRUE(above.has_value());
  EXPECT_NEAR(RadToDeg(*above), -89.0, 0.5);
}

TEST(PixelMoments, ClosingAngleMatchesTheBarAtManyAnglesAndOffCentres) {
  // Every 7.5° round the half turn, centres off the pixel grid: within 0.5°, always in [−π/2, π/2).
  for (int k = 0; k < 24; ++k) {
    const Bar b{190.3 + k, 205.7 - k, 140, 20, -90.0 + 7.5 * k};
    const std::optional<double> c = BarMoments(b).ClosingAngle();
    ASSERT_TRUE(c.has_value()) << b.axis_deg;
    EXPECT_NEAR(ClosingErrorDeg(c, b.ClosingRad()), 0.0, 0.5) << b.axis_deg;
    EXPECT_GE(*c, -kPi / 2) << b.axis_deg;
    EXPECT_LT(*c, kPi / 2) << b.axis_deg;
  }
}

TEST(PixelMoments, NoAxisForARoundBlobTooFewPixelsOrTooLittleElongation) {
  EXPECT_FALSE(PixelMoments{}.ClosingAngle().has_value());
  // A disc of radius 30.
  const PixelMoments disc =
      Rasterise([](double u, double v) { return std::hypot(u - 200.3, v - 199.6) <= 30.0; });
  EXPECT_GT(disc.n, 2000);
  EXPECT_FALSE(disc.ClosingAngle().has_value());
  // A 10 × 1 line: well elongated, but under the 20 pixels asked for by default.
  PixelMoments line;
  for (int u = 0; u < 10; ++u) line.Add(100 + u, 50);
  EXPECT_FALSE(line.ClosingAngle().has_value());
  EXPECT_FALSE(line.ClosingAngle(11).has_value());
  const std::optional<double> few = line.ClosingAngle(10);  // min_pixels is what decided it
  ASSERT_TRUE(few.has_value());
  EXPECT_NEAR(ClosingErrorDeg(few, DegToRad(-90.0)), 0.0, 1e-9);
  // A 2:1 rectangle: its spreads differ by 2, above 1.5 (the default) and below 2.5.
  const PixelMoments stubby = BarMoments({200, 200, 80, 40, 0.0});
  EXPECT_TRUE(stubby.ClosingAngle().has_value());
  EXPECT_TRUE(stubby.ClosingAngle(20, 1.9).has_value());
  EXPECT_FALSE(stubby.ClosingAngle(20, 2.1).has_value());
  EXPECT_FALSE(stubby.ClosingAngle(20, 2.5).has_value());
}

TEST(PixelMoments, AnElongationBelowOneIsRejectedByValue) {
  const PixelMoments m = BarMoments({200, 200, 120, 16, 0.0});
  EXPECT_NO_THROW(m.ClosingAngle(20, 1.0));
  EXPECT_THROW(m.ClosingAngle(20, 0.5), std::invalid_argument);
  EXPECT_THROW(m.ClosingAngle(20, -2.0), std::invalid_argument);
  EXPECT_THROW(m.ClosingAngle(20, std::nan("")), std::invalid_argument);
  // Checked before anything else: with no pixels too.
  EXPECT_THROW(PixelMoments{}.ClosingAngle(20, 0.0), std::invalid_argument);
  const std::string what = test::ErrorOf<std::invalid_argument>([&] { m.ClosingAngle(20, 0.5); });
  EXPECT_NE(what.find("min_elongation"), std::string::npos) << what;
  EXPECT_NE(what.find("0.5"), std::string::npos) << what;
}

TEST(CentreOnChord, AGraspAcrossAHorizontalBarMovesToItsMiddleAlongTheOpeningOnly) {
  // Rows 90..110 (20 px across), columns 100..300.
  const Bar bar{200, 100, 200, 20, 0.0};
  const auto on = [&bar](double u, double v) { return bar.Contains(u, v); };
  const Grasp g{180, 104, 40, 15, DegToRad(-90.0), 0.7};  // closing vertically, 4 px below the middle
  const Grasp c = CentreOnChord(g, on);
  EXPECT_NEAR(c.y, 100.0, 0.5);
  EXPECT_NEAR(c.x, 180.0, 1e-9);  // along the bar: unchanged
  EXPECT_DOUBLE_EQ(c.w, g.w);
  EXPECT_DOUBLE_EQ(c.h, g.h);
  EXPECT_DOUBLE_EQ(c.theta, g.theta);
  EXPECT_DOUBLE_EQ(c.score, g.score);
  // From above the middle it moves down.
  EXPECT_NEAR(CentreOnChord({250, 93, 40, 15, DegToRad(-90.0), 0.7}, on).y, 100.0, 0.5);
  // Centred already: it stays within the half-pixel step.
  EXPECT_NEAR(CentreOnChord({250, 100, 40, 15, DegToRad(-90.0), 0.7}, on).y, 100.0, 0.25);
}

TEST(CentreOnChord, AGraspAcrossATiltedBarMovesOntoItsAxisKeepingItsPlaceAlongIt) {
  // Bar up-right at +30°, 24 px across; the grasp closes across it (−60°), 7 px off its axis and
  // 25 px along it from the bar's centre.
  const Bar bar{200, 200, 200, 24, 30.0};
  const auto on = [&bar](double u, double v) { return bar.Contains(u, v); };
  const Eigen::Vector2d p = Eigen::Vector2d(200, 200) + 25.0 * bar.Along() + 7.0 * bar.Across();
  const Grasp g{p.x(), p.y(), 50, 15, bar.ClosingRad(), 0.6};
  const Grasp c = CentreOnChord(g, on);
  EXPECT_NEAR(bar.AcrossOf(c.x, c.y), 0.0, 0.5);
  EXPECT_NEAR(bar.AlongOf(c.x, c.y), 25.0, 1e-9);
  EXPECT_DOUBLE_EQ(c.w, g.w);
  EXPECT_DOUBLE_EQ(c.h, g.h);
  EXPECT_DOUBLE_EQ(c.theta, g.theta);
  EXPECT_DOUBLE_EQ(c.score, g.score);
  // The opening's sign does not matter: the same grasp on the other side of the axis.
  const Eigen::Vector2d q = Eigen::Vector2d(200, 200) - 40.0 * bar.Along() - 9.0 * bar.Across();
  const Grasp d = CentreOnChord({q.x(), q.y(), 50, 15, bar.ClosingRad(), 0.6}, on);
  EXPECT_NEAR(bar.AcrossOf(d.x, d.y), 0.0, 0.5);
  EXPECT_NEAR(bar.AlongOf(d.x, d.y), -40.0, 1e-9);
}

TEST(CentreOnChord, OffTheObjectNotFiniteOrWithoutWidthComesBackUnchanged) {
  const Bar bar{200, 100, 200, 20, 0.0};
  int calls = 0;
  const auto on = [&bar, &calls](double u, double v) {
    ++calls;
    return bar.Contains(u, v);
  };
  const Grasp off{180, 130, 40, 15, DegToRad(-90.0), 0.7};  // 20 px below the bar
  ExpectSameGrasp(CentreOnChord(off, on), off);
  for (const Grasp& g : {Grasp{std::nan(""), 104, 40, 15, DegToRad(-90.0), 0.7},
                         Grasp{180, 104, 40, 15, std::numeric_limits<double>::infinity(), 0.7},
                         Grasp{180, 104, std::nan(""), 15, DegToRad(-90.0), 0.7}}) {
    calls = 0;
    const Grasp c = CentreOnChord(g, on);
    EXPECT_EQ(calls, 0);  // the mask is not even looked at
    EXPECT_EQ(std::isnan(c.x), std::isnan(g.x));
    EXPECT_EQ(c.theta, g.theta);
    EXPECT_EQ(std::isnan(c.w), std::isnan(g.w));
    EXPECT_DOUBLE_EQ(c.y, g.y);
  }
  const Grasp no_width{180, 104, 0, 15, DegToRad(-90.0), 0.7};
  ExpectSameGrasp(CentreOnChord(no_width, on), no_width);
}

TEST(CentreOnChord, AnObjectWiderThanTheReachBothWaysLeavesItUnchanged) {
  // A 200 × 200 square, a 40 px grasp 10 px off its middle: the chord runs past w both ways.
  const auto square = [](double u, double v) { return std::abs(u - 200) <= 100 && std::abs(v - 200) <= 100; };
  const Grasp g{200, 210, 40, 15, DegToRad(-90.0), 0.5};
  ExpectSameGrasp(CentreOnChord(g, square), g);
  // A 60 px chord, the grasp 5 px off its middle: reaches of 35 and 25 fit in w = 40, not in 0.5 w.
  const Bar bar{200, 100, 200, 60, 0.0};
  const auto on = [&bar](double u, double v) { return bar.Contains(u, v); };
  const Grasp near{150, 105, 40, 15, DegToRad(-90.0), 0.5};
  EXPECT_NEAR(CentreOnChord(near, on).y, 100.0, 0.5);
  ExpectSameGrasp(CentreOnChord(near, on, 0.5), near);
  EXPECT_NEAR(CentreOnChord(near, on, 2.0).y, 100.0, 0.5);
}

TEST(CentreOnChord, AReachThatIsNotPositiveAndFiniteIsRejectedByValue) {
  const auto on = [](double, double) { return true; };
  const Grasp g{100, 100, 40, 15, 0.0, 0.5};
  for (const double bad : {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    EXPECT_THROW(CentreOnChord(g, on, bad), std::invalid_argument) << bad;
  }
  const std::string what = test::ErrorOf<std::invalid_argument>([&] { CentreOnChord(g, on, -1.5); });
  EXPECT_NE(what.find("max_reach_w"), std::string::npos) << what;
  EXPECT_NE(what.find("-1.5"), std::string::npos) << what;
}

class RefineOnMaskTest : public ::testing::Test {
 protected:
  // Up-right at +30°: closing at −60°; 24 px across.
  const Bar bar_{200, 200, 200, 24, 30.0};
  const PixelMoments moments_ = BarMoments(bar_);
  const std::function<bool(double, double)> on_ = [this](double u, double v) { return bar_.Contains(u, v); };
  Grasp OffCentre(double theta_deg) const {
    const Eigen::Vector2d p = Eigen::Vector2d(200, 200) + 20.0 * bar_.Along() + 6.0 * bar_.Across();
    return Grasp{p.x(), p.y(), 50, 15, DegToRad(theta_deg), 0.8};
  }
};

TEST_F(RefineOnMaskTest, TheMaskAngleReplacesOneWithinTheToleranceAndTheGraspIsCentred) {
  const Grasp g = OffCentre(-55.0);  // 5° from the bar's closing direction
  const MaskRefinement r = RefineOnMask(g, moments_, on_, 10.0);
  ASSERT_TRUE(r.theta3_deg.has_value());
  EXPECT_NEAR(*r.theta3_deg, -60.0, 0.5);
  EXPECT_TRUE(r.angle_replaced);
  EXPECT_NEAR(r.grasp.theta, DegToRad(*r.theta3_deg), 1e-12);
  EXPECT_NEAR(bar_.AcrossOf(r.grasp.x, r.grasp.y), 0.0, 0.5);
  EXPECT_NEAR(bar_.AlongOf(r.grasp.x, r.grasp.y), 20.0, 0.1);  // moved across the bar (θ3 ≈ its normal)
  EXPECT_DOUBLE_EQ(r.grasp.w, g.w);
  EXPECT_DOUBLE_EQ(r.grasp.h, g.h);
  EXPECT_DOUBLE_EQ(r.grasp.score, g.score);
  // The tolerance is inclusive: exactly the difference still replaces.
  const double diff = RadToDeg(GraspAngleDistance(g.theta, DegToRad(*r.theta3_deg)));
  EXPECT_TRUE(RefineOnMask(g, moments_, on_, diff).angle_replaced);
}

TEST_F(RefineOnMaskTest, AcrossTheNinetyDegreeWrapTheAnglesAgreeModulo180) {
  // A bar at +2°: closing at 92°, i.e. −88°; the grasp at 87° is 5° from it modulo 180°.
  const Bar flat{200, 200, 200, 24, 2.0};
  const auto on = [&flat](double u, double v) { return flat.Contains(u, v); };
  const Grasp g{195, 204, 50, 15, DegToRad(87.0), 0.8};
  const MaskRefinement r = RefineOnMask(g, BarMoments(flat), on, 10.0);
  ASSERT_TRUE(r.theta3_deg.has_value());
  EXPECT_NEAR(*r.theta3_deg, -88.0, 0.5);
  EXPECT_TRUE(r.angle_replaced);
  EXPECT_NEAR(RadToDeg(r.grasp.theta), -88.0, 0.5);
  EXPECT_NEAR(flat.AcrossOf(r.grasp.x, r.grasp.y), 0.0, 0.5);
}

TEST_F(RefineOnMaskTest, OutsideTheToleranceTheAngleIsKeptAndThetaThreeStillReported) {
  const Grasp g = OffCentre(-30.0);  // 30° from the bar's closing direction
  const MaskRefinement r = RefineOnMask(g, moments_, on_, 10.0);
  ASSERT_TRUE(r.theta3_deg.has_value());
  EXPECT_NEAR(*r.theta3_deg, -60.0, 0.5);
  EXPECT_FALSE(r.angle_replaced);
  EXPECT_DOUBLE_EQ(r.grasp.theta, g.theta);
  // Still centred, along its own opening: the middle of a chord of a strip lies on its axis.
  EXPECT_NEAR(bar_.AcrossOf(r.grasp.x, r.grasp.y), 0.0, 0.5);
  EXPECT_DOUBLE_EQ(r.grasp.w, g.w);
  EXPECT_DOUBLE_EQ(r.grasp.score, g.score);
  // Tolerance 0 replaces nothing that differs.
  EXPECT_FALSE(RefineOnMask(OffCentre(-55.0), moments_, on_, 0.0).angle_replaced);
}

TEST_F(RefineOnMaskTest, ARoundMaskHasNoAxisButTheGraspIsStillCentred) {
  const auto disc = [](double u, double v) { return std::hypot(u - 100, v - 100) <= 20.0; };
  const PixelMoments m = Rasterise(disc);
  const Grasp g{100, 108, 50, 15, DegToRad(-90.0), 0.6};  // 8 px below the centre, closing vertically
  const MaskRefinement r = RefineOnMask(g, m, disc, 10.0);
  EXPECT_FALSE(r.theta3_deg.has_value());
  EXPECT_FALSE(r.angle_replaced);
  EXPECT_DOUBLE_EQ(r.grasp.theta, g.theta);
  EXPECT_NEAR(r.grasp.y, 100.0, 0.5);
  EXPECT_NEAR(r.grasp.x, 100.0, 1e-9);
}

TEST_F(RefineOnMaskTest, ANonFiniteGraspReportsThetaThreeButIsNotTouched) {
  const Grasp g{std::nan(""), 200, 50, 15, DegToRad(-55.0), 0.8};
  const MaskRefinement r = RefineOnMask(g, moments_, on_, 10.0);
  ASSERT_TRUE(r.theta3_deg.has_value());
  EXPECT_FALSE(r.angle_replaced);
  EXPECT_TRUE(std::isnan(r.grasp.x));
  EXPECT_DOUBLE_EQ(r.grasp.theta, g.theta);
}

TEST_F(RefineOnMaskTest, ANegativeOrNonFiniteToleranceIsRejectedByValue) {
  const Grasp g = OffCentre(-55.0);
  EXPECT_THROW(RefineOnMask(g, moments_, on_, -1.0), std::invalid_argument);
  EXPECT_THROW(RefineOnMask(g, moments_, on_, std::nan("")), std::invalid_argument);
  EXPECT_THROW(RefineOnMask(g, moments_, on_, std::numeric_limits<double>::infinity()),
               std::invalid_argument);
  const std::string what =
      test::ErrorOf<std::invalid_argument>([&] { RefineOnMask(g, moments_, on_, -2.5); });
  EXPECT_NE(what.find("-2.5"), std::string::npos) << what;
}

}  // namespace
}  // namespace graspkit
