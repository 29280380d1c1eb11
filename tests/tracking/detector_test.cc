// Marker detection on frames drawn here with OpenCV (exact sub-pixel truth).
#include "coplanar/detect/detector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "coplanar/core/error.h"
#include "tracking_test_util.h"

namespace coplanar {
namespace {

using testing::AddNoise;
using testing::DrawDisc;

// Noise 2, blur 0.6, no codec: largest centroid error (the RMSE is held to
// half of it). A binary mask quantises the edge: coarser.
constexpr double kIntensityCentroidTolPx = 0.1;
constexpr double kMaskCentroidTolPx = 0.3;

const cv::Scalar kGreen(0, 220, 0);
const cv::Scalar kMagenta(220, 0, 220);
const cv::Scalar kGrey(115, 120, 118);

TEST(Detector, SubPixelCentroidOfBlurredNoisyDisc) {
  const MarkerSet markers = MarkerSet::Default();
  for (CentroidWeighting w :
       {CentroidWeighting::kIntensity, CentroidWeighting::kMask}) {
    DetectOptions options;
    options.weighting = w;
    MarkerDetector detector(markers, options);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0, 1);
    for (double radius : {3.0, 5.0, 9.0, 20.0}) {
      double sum2 = 0, worst = 0;
      const int trials = 40;
      for (int t = 0; t < trials; ++t) {
        cv::Mat img(140, 180, CV_8UC3, kGrey);
        const Eigen::Vector2d c(60 + 40 * u(rng), 50 + 30 * u(rng));
        DrawDisc(&img, c, radius, kGreen);
        cv::GaussianBlur(img, img, cv::Size(0, 0), 0.6);
        AddNoise(&img, 2.0, 100 + t);
        const std::vector<Detection> d = detector.Detect(img);
        ASSERT_EQ(d.size(), 1u) << "radius " << radius << " trial " << t;
        const double e = (d[0].pixel - c).norm();
        sum2 += e * e;
        worst = std::max(worst, e);
        EXPECT_NEAR(d[0].radius_px, radius, 0.15 * radius + 0.5);
        EXPECT_EQ(d[0].leg, 0);
      }
      const double tol = w == CentroidWeighting::kMask
                             ? kMaskCentroidTolPx
                             : kIntensityCentroidTolPx;
      EXPECT_LT(std::sqrt(sum2 / trials), 0.5 * tol)
          << ToString(w) << " radius " << radius;
      EXPECT_LT(worst, tol) << ToString(w) << " radius " << radius;
    }
  }
}

// The position sd follows size and contrast: smaller for a larger marker,
// larger with more noise or less contrast, and covers the actual error.
TEST(Detector, PositionSdFollowsSizeNoiseAndContrast) {
  MarkerDetector detector(MarkerSet::Default(), DetectOptions());
  auto sd_of = [&](double radius, double noise, const cv::Scalar& colour,
                   double* worst_error) {
    double sum = 0;
    const int trials = 12;
    for (int t = 0; t < trials; ++t) {
      cv::Mat img(140, 180, CV_8UC3, kGrey);
      const Eigen::Vector2d c(80.3 + 0.07 * t, 70.6 - 0.05 * t);
      DrawDisc(&img, c, radius, colour);
      cv::GaussianBlur(img, img, cv::Size(0, 0), 0.6);
      AddNoise(&img, noise, 300 + t);
      const std::vector<Detection> d = detector.Detect(img);
      EXPECT_EQ(d.size(), 1u);
      if (d.empty()) return std::nan("");
      EXPECT_TRUE(std::isfinite(d[0].sd_px));
      EXPECT_GT(d[0].contrast, 0);
      sum += d[0].sd_px;
      *worst_error = std::max(*worst_error, (d[0].pixel - c).norm());
    }
    return sum / trials;
  };
  double worst = 0;
  const double small = sd_of(5, 2, kGreen, &worst);
  const double large = sd_of(15, 2, kGreen, &worst);
  const double noisy = sd_of(5, 10, kGreen, &worst);
  const double faint = sd_of(5, 10, cv::Scalar(80, 190, 80), &worst);
  std::printf(
      "sd_px: r5 %.3f, r15 %.3f, r5 noise 10 %.3f, faint %.3f; "
      "worst error %.3f px\n",
      small, large, noisy, faint, worst);
  EXPECT_LT(large, small);
  EXPECT_GT(noisy, small);
  EXPECT_GT(faint, noisy);
  // 3 sd (per axis) cover every error, yet the sd stays small.
  EXPECT_LT(worst, 3 * std::min({small, large, noisy, faint}) * M_SQRT2);
  EXPECT_LT(small, 0.2);
}

TEST(Detector, ShapeAndSizeGatesRejectClutter) {
  MarkerDetector detector(MarkerSet::Default(), DetectOptions());
  cv::Mat img(400, 600, CV_8UC3, kGrey);
  // Clutter: a stripe, a poster-sized block, a speck, a ring.
  cv::line(img, {20, 350}, {580, 360}, kMagenta, 6, cv::LINE_AA);
  cv::rectangle(img, {30, 30}, {230, 180}, kGreen, cv::FILLED);
  cv::circle(img, {300, 60}, 1, kGreen, cv::FILLED);
  cv::circle(img, {450, 80}, 25, kMagenta, 3, cv::LINE_AA);
  // One marker of each colour.
  DrawDisc(&img, {320.3, 240.7}, 8, kGreen);
  DrawDisc(&img, {480.6, 250.2}, 8, kMagenta);
  DetectStats stats;
  const std::vector<Detection> d = detector.Detect(img, nullptr, &stats);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].leg, 0);
  EXPECT_NEAR(d[0].pixel.x(), 320.3, 0.05);
  EXPECT_EQ(d[1].leg, 1);
  EXPECT_NEAR(d[1].pixel.x(), 480.6, 0.05);
  EXPECT_GT(stats.rejected_shape + stats.rejected_area, 0);
}

// Without the outline fit (DetectOptions::fit_partial, see
// partial_marker_test.cc) the whole-marker gates reject partial blobs.
DetectOptions WholeOnly() {
  DetectOptions o;
  o.fit_partial = false;
  return o;
}

TEST(Detector, HalfCoveredMarkerIsRejectedAsLopsided) {
  MarkerDetector detector(MarkerSet::Default(), WholeOnly());
  cv::Mat img(120, 160, CV_8UC3, kGrey);
  DrawDisc(&img, {80.4, 60.2}, 9, kGreen);
  cv::rectangle(img, {80, 0}, {160, 120}, cv::Scalar(60, 45, 40), cv::FILLED);
  DetectStats stats;
  EXPECT_TRUE(detector.Detect(img, nullptr, &stats).empty());
  EXPECT_EQ(stats.rejected_asymmetry + stats.rejected_shape, 1);
}

// A marker with a chord cut off by a body part (grey, drawn over it) is
// refused by the outline test, which the older gates let through; the
// whole marker is kept.
TEST(Detector, MarkerWithAChordCutOffIsRejectedByItsOutline) {
  const MarkerSet markers = MarkerSet::Default();
  DetectOptions no_gate = WholeOnly();
  no_gate.max_edge_deficit_px = 0;
  MarkerDetector with(markers, WholeOnly()), without(markers, no_gate);
  const double r = 9.0, depth = 2.0;  // ~10 % of the disc covered
  for (int t = 0; t < 8; ++t) {
    const double angle = t * M_PI / 4 + 0.3;
    const Eigen::Vector2d c(80.3, 70.6), n(std::cos(angle), std::sin(angle));
    cv::Mat whole(140, 160, CV_8UC3, kGrey);
    DrawDisc(&whole, c, r, kGreen);
    cv::Mat cut = whole.clone();
    // Half-plane beyond the chord at distance r - depth from the centre.
    const Eigen::Vector2d e = c + (r - depth) * n, d(-n.y(), n.x());
    auto pt = [](const Eigen::Vector2d& p) {
      return cv::Point(static_cast<int>(std::lround(p.x() * 16)),
                       static_cast<int>(std::lround(p.y() * 16)));
    };
    const cv::Point quad[4] = {pt(e + 30 * d), pt(e + 30 * d + 30 * n),
                               pt(e - 30 * d + 30 * n), pt(e - 30 * d)};
    cv::fillConvexPoly(cut, quad, 4, cv::Scalar(60, 70, 90), cv::LINE_AA, 4);
    for (cv::Mat* img : {&whole, &cut}) {
      cv::GaussianBlur(*img, *img, cv::Size(0, 0), 0.6);
      AddNoise(img, 2.0, 30 + t);
    }
    DetectStats stats;
    const auto w = with.Detect(whole, nullptr, &stats);
    ASSERT_EQ(w.size(), 1u) << "angle " << angle;
    EXPECT_LT(w[0].edge_deficit_px, 0.3) << "angle " << angle;
    EXPECT_EQ(with.Detect(cut, nullptr, &stats).size(), 0u)
        << "angle " << angle;
    EXPECT_EQ(stats.rejected_edge, 1);
    const auto u = without.Detect(cut);
    ASSERT_EQ(u.size(), 1u) << "the other gates pass it; angle " << angle;
    EXPECT_GT(u[0].edge_deficit_px, DetectOptions().max_edge_deficit_px);
  }
  DetectOptions bad;
  bad.max_edge_deficit_px = NAN;
  EXPECT_THROW(bad.Check(), InputError);
}

TEST(Detector, MarkerCutByTheImageBorderIsRejected) {
  MarkerDetector detector(MarkerSet::Default(), WholeOnly());
  cv::Mat img(120, 160, CV_8UC3, kGrey);
  DrawDisc(&img, {3.0, 60.0}, 8, kGreen);
  DetectStats stats;
  EXPECT_TRUE(detector.Detect(img, nullptr, &stats).empty());
  EXPECT_EQ(stats.rejected_border, 1);
}

TEST(Detector, SearchWindowsLimitTheSearchToTheirLeg) {
  MarkerDetector detector(MarkerSet::Default(), DetectOptions());
  cv::Mat img(300, 400, CV_8UC3, kGrey);
  DrawDisc(&img, {100.5, 100.5}, 7, kGreen);
  DrawDisc(&img, {300.5, 200.5}, 7, kGreen);
  DrawDisc(&img, {110.5, 200.5}, 7, kMagenta);
  EXPECT_EQ(detector.Detect(img).size(), 3u);
  // The window around the first marker, for the green leg only; a window
  // that cuts a marker still finds it whole.
  const std::vector<SearchWindow> windows = {{0, cv::Rect(60, 60, 80, 160)},
                                             {0, cv::Rect(296, 196, 10, 10)}};
  const std::vector<Detection> d = detector.Detect(img, &windows);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_NEAR(d[0].pixel.x(), 100.5, 0.05);
  EXPECT_NEAR(d[1].pixel.x(), 300.5, 0.05);
  EXPECT_NEAR(d[1].pixel.y(), 200.5, 0.05);
}

TEST(Detector, HueRangeThroughZeroForRedMarkers) {
  MarkerSet markers = MarkerSet::Default();
  markers.legs.resize(1);
  markers.legs[0].colour = {170, 10, 100, 255, 60, 255};  // red wraps
  MarkerDetector detector(markers, DetectOptions());
  cv::Mat img(120, 200, CV_8UC3, kGrey);
  DrawDisc(&img, {50.2, 60.7}, 6, cv::Scalar(20, 0, 230));   // hue ~177
  DrawDisc(&img, {140.6, 60.1}, 6, cv::Scalar(0, 25, 230));  // hue ~3
  const std::vector<Detection> d = detector.Detect(img);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_NEAR(d[0].pixel.x() + d[1].pixel.x(), 50.2 + 140.6, 0.1);
}

TEST(Detector, HsvConversionMatchesOpenCv) {
  cv::Mat bgr(64, 64, CV_8UC3);
  cv::randu(bgr, 0, 256);
  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      const cv::Vec3b q = hsv.at<cv::Vec3b>(y, x);
      int h, s, v;
      BgrToHsv(p[0], p[1], p[2], &h, &s, &v);
      const int dh = std::abs(h - q[0]);
      EXPECT_LE(std::min(dh, 180 - dh), 1);
      EXPECT_LE(std::abs(s - q[1]), 1);
      EXPECT_EQ(v, q[2]);
    }
  }
}

TEST(DetectOptions, CheckNamesTheBadField) {
  DetectOptions o;
  o.min_circularity = 1.5;
  try {
    o.Check();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("min_circularity"), std::string::npos);
  }
  EXPECT_THROW(CentroidWeightingFromString("median", "--centroid"), InputError);
  EXPECT_EQ(CentroidWeightingFromString("mask", "x"), CentroidWeighting::kMask);
}

}  // namespace
}  // namespace coplanar
