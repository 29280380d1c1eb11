// Partly covered and border-cut markers measured by the circle of their
// visible outline (issue 11), on frames drawn here (exact sub-pixel truth).
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "coplanar/detect/circle_fit.h"
#include "coplanar/detect/detector.h"
#include "coplanar/detect/disc_fit.h"
#include "tracking_test_util.h"

namespace coplanar {
namespace {

using testing::AddNoise;
using testing::DrawDisc;

const cv::Scalar kGreen(0, 220, 0);
const cv::Scalar kGrey(115, 120, 118);
const cv::Scalar kTrousers(88, 66, 52);

// Issue 11's targets by covered fraction (0-10, 10-25, 25-50 %), px.
constexpr double kRmseByCover[3] = {0.3, 0.5, 1.0};
constexpr double kMaxErrorPx = 2.0;

DetectOptions FitPartial() {
  DetectOptions o;
  o.fit_partial = true;
  return o;
}

TEST(CircleFit, ArcWithAChordRecoversTheCircle) {
  // 150 deg of a circle of radius 8 and the chord closing it (outliers).
  const Eigen::Vector2d c(20.3, 17.8);
  std::vector<Eigen::Vector2d> points;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.08);
  for (int i = 0; i <= 40; ++i) {
    const double a = (-75 + 150.0 * i / 40) * M_PI / 180;
    points.push_back(c + (8 + noise(rng)) *
                             Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  const Eigen::Vector2d p = points.front(), q = points.back();
  for (int i = 1; i < 20; ++i) points.push_back(p + (q - p) * i / 20.0);
  for (double prior : {0.0, 8.2}) {
    const CircleFit fit = FitCircle(points, prior, 3, 40);
    ASSERT_TRUE(fit.ok) << prior;
    EXPECT_LT((fit.centre - c).norm(), 0.15) << prior;
    EXPECT_NEAR(fit.radius, 8, 0.25) << prior;
    EXPECT_NEAR(fit.visible_arc_deg, 150, 10) << prior;
    EXPECT_GT(fit.sd_px, 0);
    EXPECT_LT(fit.sd_px, 0.2);
  }
}

// A marker of radius r with the half-plane beyond a chord at distance
// r - depth from its centre painted over (a body part in front).
cv::Mat CoveredMarker(const Eigen::Vector2d& c, double r, double depth,
                      double angle, std::uint64_t seed) {
  cv::Mat img(160, 180, CV_8UC3, kGrey);
  DrawDisc(&img, c, r, kGreen);
  const Eigen::Vector2d n(std::cos(angle), std::sin(angle));
  const Eigen::Vector2d e = c + (r - depth) * n, d(-n.y(), n.x());
  auto pt = [](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>(std::lround(p.x() * 16)),
                     static_cast<int>(std::lround(p.y() * 16)));
  };
  const cv::Point quad[4] = {pt(e + 60 * d), pt(e + 60 * d + 60 * n),
                             pt(e - 60 * d + 60 * n), pt(e - 60 * d)};
  cv::fillConvexPoly(img, quad, 4, kTrousers, cv::LINE_AA, 4);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 0.6);
  AddNoise(&img, 2.0, seed);
  return img;
}

// Covered fraction of a disc cut by a chord `depth` deep.
double ChordCover(double r, double depth) {
  const double h = r - depth;  // chord's distance from the centre
  return (r * r * std::acos(h / r) - h * std::sqrt(r * r - h * h)) /
         (M_PI * r * r);
}

TEST(PartialMarker, ChordCoverIsMeasuredFromTheVisibleOutline) {
  MarkerDetector detector(MarkerSet::Default(), FitPartial());
  double sum2[3] = {0, 0, 0}, worst = 0;
  int count[3] = {0, 0, 0}, missed = 0;
  double last_sd = 0;
  for (double cover : {0.05, 0.08, 0.15, 0.22, 0.3, 0.4, 0.48}) {
    double sd_sum = 0;
    int sd_n = 0;
    for (double r : {6.0, 9.0}) {
      // Depth of the chord that covers `cover` of the disc (bisection).
      double lo = 0, hi = 2 * r;
      for (int i = 0; i < 50; ++i) {
        const double mid = 0.5 * (lo + hi);
        (ChordCover(r, mid) < cover ? lo : hi) = mid;
      }
      for (int t = 0; t < 8; ++t) {
        const double angle = t * M_PI / 4 + 0.3;
        const Eigen::Vector2d c(90.3 + 0.1 * t, 80.6 - 0.07 * t);
        const cv::Mat img = CoveredMarker(c, r, lo, angle, 50 + t);
        const std::vector<SearchWindow> windows = {
            {0, cv::Rect(40, 30, 100, 100), r}};
        const std::vector<Detection> d = detector.Detect(img, &windows);
        if (d.size() != 1u) {
          ++missed;
          continue;
        }
        const double e = (d[0].pixel - c).norm();
        const int bin = cover < 0.1 ? 0 : cover < 0.25 ? 1 : 2;
        sum2[bin] += e * e;
        ++count[bin];
        worst = std::max(worst, e);
        if (d[0].partial) {
          EXPECT_NEAR(d[0].fit.covered, cover, 0.12) << cover;
          sd_sum += d[0].sd_px, ++sd_n;
        }
      }
    }
    if (sd_n > 0 && cover >= 0.15) {
      // The less of the outline is seen, the larger the sd.
      EXPECT_GT(sd_sum / sd_n, last_sd) << cover;
      last_sd = sd_sum / sd_n;
    }
  }
  for (int b = 0; b < 3; ++b) {
    ASSERT_GT(count[b], 0);
    const double rmse = std::sqrt(sum2[b] / count[b]);
    std::printf("covered bin %d: %d markers, RMSE %.3f px\n", b, count[b],
                rmse);
    EXPECT_LE(rmse, kRmseByCover[b]) << "bin " << b;
  }
  std::printf("worst %.3f px, missed %d\n", worst, missed);
  EXPECT_LE(worst, kMaxErrorPx);
  EXPECT_EQ(missed, 0);
}

TEST(PartialMarker, MarkerCutByTheImageBorderIsMeasured) {
  MarkerDetector detector(MarkerSet::Default(), FitPartial());
  for (double x : {5.0, 3.0, 1.5, 0.2}) {
    cv::Mat img(120, 160, CV_8UC3, kGrey);
    const Eigen::Vector2d c(x, 60.4);
    DrawDisc(&img, c, 8, kGreen);
    cv::GaussianBlur(img, img, cv::Size(0, 0), 0.6);
    AddNoise(&img, 2.0, 9);
    DetectStats stats;
    const std::vector<SearchWindow> windows = {{0, cv::Rect(0, 30, 40, 60), 8}};
    const std::vector<Detection> d = detector.Detect(img, &windows, &stats);
    ASSERT_EQ(d.size(), 1u) << x;
    EXPECT_TRUE(d[0].partial);
    EXPECT_LT((d[0].pixel - c).norm(), 0.5) << x;
    EXPECT_EQ(stats.partial, 1);
  }
}

TEST(PartialMarker, ShortArcIsRefused) {
  // Only a cap of the disc is visible (about 95 % covered): its arc is
  // under 90 deg.
  MarkerDetector detector(MarkerSet::Default(), FitPartial());
  const cv::Mat img = CoveredMarker({90.3, 80.6}, 12, 21.5, 0.7, 5);
  DetectStats stats;
  const std::vector<SearchWindow> windows = {
      {0, cv::Rect(40, 30, 100, 100), 12}};
  EXPECT_TRUE(detector.Detect(img, &windows, &stats).empty());
}

TEST(PartialMarker, ClutterShapesAreNotFittedAsMarkers) {
  MarkerDetector detector(MarkerSet::Default(), FitPartial());
  cv::Mat img(400, 600, CV_8UC3, kGrey);
  cv::line(img, {20, 350}, {580, 360}, kGreen, 6, cv::LINE_AA);
  cv::ellipse(img, {300, 200}, {30, 6}, 20, 0, 360, kGreen, cv::FILLED,
              cv::LINE_AA);
  cv::rectangle(img, {100, 100}, {124, 140}, kGreen, cv::FILLED);
  DetectStats stats;
  const std::vector<Detection> d = detector.Detect(img, nullptr, &stats);
  EXPECT_TRUE(d.empty());
}

TEST(PartialMarker, WholeMarkerIsExactlyAsBefore) {
  DetectOptions old_path;
  old_path.fit_partial = false;
  MarkerDetector now(MarkerSet::Default(), FitPartial()),
      before(MarkerSet::Default(), old_path);
  for (int t = 0; t < 10; ++t) {
    cv::Mat img(140, 180, CV_8UC3, kGrey);
    DrawDisc(&img, {70.2 + 3.1 * t, 60.7 + 0.9 * t}, 4 + t, kGreen);
    cv::GaussianBlur(img, img, cv::Size(0, 0), 0.6);
    AddNoise(&img, 2.0, 70 + t);
    const auto a = now.Detect(img), b = before.Detect(img);
    ASSERT_EQ(a.size(), 1u);
    ASSERT_EQ(b.size(), 1u);
    EXPECT_FALSE(a[0].partial);
    EXPECT_EQ(a[0].pixel, b[0].pixel);
    EXPECT_EQ(a[0].sd_px, b[0].sd_px);
  }
}

// A window's fit zone (SearchWindow::fit_whole_px, set by the tracker
// around a returning marker's prediction): whole markers inside it carry
// their disc fit, others do not, and the whole-marker measurement is the
// same either way.
TEST(PartialMarker, WholeMarkersNearAFitCentreCarryTheirDiscFit) {
  MarkerDetector detector(MarkerSet::Default(), FitPartial());
  cv::Mat img(140, 220, CV_8UC3, kGrey);
  const Eigen::Vector2d near(60.3, 70.6), far(160.7, 70.2);
  DrawDisc(&img, near, 7, kGreen);
  DrawDisc(&img, far, 7, kGreen);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 0.6);
  AddNoise(&img, 2.0, 21);
  const cv::Rect all(0, 0, img.cols, img.rows);
  SearchWindow zone{0, all, 7, Eigen::Vector2d(62, 69), 10};
  const std::vector<SearchWindow> with = {zone}, without = {{0, all, 7}};
  const std::vector<Detection> a = detector.Detect(img, &with);
  const std::vector<Detection> b = detector.Detect(img, &without);
  ASSERT_EQ(a.size(), 2u);
  ASSERT_EQ(b.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const bool is_near = (a[i].pixel - near).norm() < 1;
    EXPECT_FALSE(a[i].partial);
    EXPECT_EQ(a[i].fit.ok, is_near) << i;
    EXPECT_FALSE(b[i].fit.ok) << i;
    EXPECT_EQ(a[i].pixel, b[i].pixel);
    if (is_near) {
      EXPECT_LT((a[i].fit.pixel - near).norm(), 0.3);
    }
  }
}

// A disc 40 % hidden behind a straight edge (an occluder's), weights from
// exact coverage: with the occluder's half-plane in the model the centre
// is found; FitDisc's Tukey weights let the disc slide into the
// background it then takes for the occluder.
TEST(OccludedDiscFit, DiscCutByAStraightEdgeIsPlaced) {
  const int w = 32, h = 32;
  const double r = 6.0;
  for (double angle : {0.4, 2.0, 3.9}) {
    const Eigen::Vector2d c(15.3, 16.6);
    const Eigen::Vector2d n(std::cos(angle), std::sin(angle));
    const double offset = 0.25 * r;  // the chord hides about 34 %
    std::vector<float> weight(w * h, 0.f);
    double area = 0;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        int in = 0;
        for (int sy = 0; sy < 8; ++sy) {
          for (int sx = 0; sx < 8; ++sx) {
            const Eigen::Vector2d q(x + (sx + 0.5) / 8 - 0.5,
                                    y + (sy + 0.5) / 8 - 0.5);
            in += (q - c).norm() <= r && n.dot(q - c) <= offset;
          }
        }
        weight[y * w + x] = in / 64.f;
        area += in / 64.0;
      }
    }
    const Eigen::Vector2d start = c - 0.8 * n;  // the outline's circle
    const DiscFit occluded =
        FitOccludedDisc(weight, w, h, 0, 0, 0.0, start, 0.9 * r, r);
    const DiscFit plain = FitDisc(weight, w, h, 0, 0, 0.0, start, 0.9 * r, r);
    ASSERT_TRUE(occluded.ok) << angle;
    EXPECT_LT((occluded.centre - c).norm(), 0.1) << angle;
    EXPECT_NEAR(occluded.covered, 1 - area / (M_PI * r * r), 0.05) << angle;
    if (plain.ok) {
      EXPECT_LT((occluded.centre - c).norm(), (plain.centre - c).norm())
          << angle;
    }
  }
}

}  // namespace
}  // namespace coplanar
