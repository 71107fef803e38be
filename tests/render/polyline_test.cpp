#include "render/polyline.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace trackbench::render {
namespace {

PolylineTolerance constant(double t) {
  return [t](const Eigen::Vector2d&, const Eigen::Vector2d&) { return t; };
}

double distance_to_segment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + s * ab)).norm();
}

// The largest distance from a left-out point to the kept segment that replaces it.
double worst_deviation(const std::vector<Eigen::Vector2d>& pts, const std::vector<std::size_t>& kept) {
  double worst = 0.0;
  for (std::size_t k = 0; k + 1 < kept.size(); ++k)
    for (std::size_t i = kept[k] + 1; i < kept[k + 1]; ++i)
      worst = std::max(worst, distance_to_segment(pts[i], pts[kept[k]], pts[kept[k + 1]]));
  return worst;
}

std::vector<Eigen::Vector2d> arc(int n, double radius, double turn_rad) {
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i <= n; ++i) {
    const double a = turn_rad * i / n;
    pts.emplace_back(radius * std::sin(a), radius * (1.0 - std::cos(a)));
  }
  return pts;
}

TEST(SimplifyPolyline, KeepsOnlyTheEndsOfAStraightLine) {
  std::vector<Eigen::Vector2d> line;
  for (int i = 0; i <= 100; ++i) line.emplace_back(0.01 * i, 0.005 * i);
  EXPECT_EQ(simplify_polyline(line, constant(1e-4)), (std::vector<std::size_t>{0, 100}));
}

TEST(SimplifyPolyline, ThinsACircleToTheChordThatTheToleranceAllows) {
  // A chord c of a circle of radius R passes s = c^2 / (8 R) from the arc at its middle, so
  // the longest chord within t is c = sqrt(8 R t): for R = 1 m and t = 1 mm, c = 8.94 cm and
  // 2 pi / 0.0894 = 70.2 chords a turn. The kept points must be input points (1 mm apart
  // here), so each chord is a little shorter: 71 to 75 chords, never fewer than 71.
  const auto circle = arc(6283, 1.0, 2.0 * M_PI);
  const auto kept = simplify_polyline(circle, constant(1e-3));
  EXPECT_GE(kept.size() - 1, 71u);
  EXPECT_LE(kept.size() - 1, 75u);
  EXPECT_EQ(kept.front(), 0u);
  EXPECT_EQ(kept.back(), circle.size() - 1);
  EXPECT_LE(worst_deviation(circle, kept), 1e-3 * (1.0 + 1e-9));
  EXPECT_GT(worst_deviation(circle, kept), 0.8e-3);  // and it uses most of what it is allowed
}

TEST(SimplifyPolyline, KeepsTheTurningPointOfAPathThatDoublesBack) {
  // Out along x to 1 m, then back to 0.5 m on the same line: every point is on the chord from
  // the start to the end, but the path's far end is 0.5 m from that chord's end.
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i <= 100; ++i) pts.emplace_back(0.01 * i, 0.0);
  for (int i = 1; i <= 50; ++i) pts.emplace_back(1.0 - 0.01 * i, 0.0);
  const auto kept = simplify_polyline(pts, constant(1e-3));
  EXPECT_NE(std::find(kept.begin(), kept.end(), 100u), kept.end());
  EXPECT_LE(worst_deviation(pts, kept), 1e-3);
}

TEST(SimplifyPolyline, CutsAtTheLongestSegmentAllowed) {
  // 1 m of straight line in 1 cm steps with segments of at most 0.25 m: 0, 0.25, 0.5, 0.75, 1.
  std::vector<Eigen::Vector2d> line;
  for (int i = 0; i <= 100; ++i) line.emplace_back(0.01 * i, 0.0);
  EXPECT_EQ(simplify_polyline(line, constant(1e-3), 0.25 + 1e-9), (std::vector<std::size_t>{0, 25, 50, 75, 100}));
  // Two points farther apart than the limit stay one segment: nothing to cut at.
  EXPECT_EQ(simplify_polyline({{0, 0}, {2, 0}}, constant(1e-3), 0.25), (std::vector<std::size_t>{0, 1}));
}

TEST(SimplifyPolyline, FollowsAToleranceThatChangesAlongTheLine) {
  // The same circle with 10 times the tolerance on its upper half (y > 1): the upper half gets
  // sqrt(10) times longer chords, about 11 against 35 on the lower half.
  const auto circle = arc(6283, 1.0, 2.0 * M_PI);
  const auto kept = simplify_polyline(
      circle, [](const Eigen::Vector2d& p, const Eigen::Vector2d&) { return p.y() > 1.0 ? 1e-2 : 1e-3; });
  const auto upper = std::count_if(kept.begin(), kept.end(), [&](std::size_t i) { return circle[i].y() > 1.0; });
  const auto lower = static_cast<long>(kept.size()) - upper;
  EXPECT_LT(upper * 2, lower);
  for (std::size_t k = 0; k + 1 < kept.size(); ++k)
    for (std::size_t i = kept[k] + 1; i < kept[k + 1]; ++i)
      EXPECT_LE(distance_to_segment(circle[i], circle[kept[k]], circle[kept[k + 1]]),
                circle[i].y() > 1.0 ? 1e-2 : 1e-3);
}

TEST(SimplifyPolyline, HandlesEmptyLonelyAndRepeatedPoints) {
  EXPECT_TRUE(simplify_polyline({}, constant(1e-3)).empty());
  EXPECT_EQ(simplify_polyline({{1, 2}}, constant(1e-3)), (std::vector<std::size_t>{0}));
  // A robot standing still logs the same point again and again.
  const std::vector<Eigen::Vector2d> still(50, Eigen::Vector2d(1, 2));
  EXPECT_EQ(simplify_polyline(still, constant(1e-3)), (std::vector<std::size_t>{0, 49}));
  // A NaN tolerance keeps the line exact rather than dropping everything.
  const auto bent = arc(20, 1.0, 1.0);
  const auto kept = simplify_polyline(bent, constant(std::nan("")));
  EXPECT_EQ(kept.size(), bent.size());
}

}  // namespace
}  // namespace trackbench::render
