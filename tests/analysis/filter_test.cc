#include "coplanar/analysis/filter.h"

#include <gtest/gtest.h>

#include <cmath>

#include "coplanar/core/error.h"

namespace coplanar {
namespace {

constexpr double kRate = 100.0;  // Hz

std::vector<double> Sine(double f_hz, int n, double phase = 0.3) {
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i)
    x[i] = std::sin(2 * M_PI * f_hz * i / kRate + phase);
  return x;
}

// Amplitude and phase of the f_hz component of x[a, b) (least squares on
// sin and cos).
void Fit(const std::vector<double>& x, double f_hz, int a, int b,
         double* amplitude, double* phase) {
  double ss = 0, sc = 0, cc = 0, xs = 0, xc = 0;
  for (int i = a; i < b; ++i) {
    const double w = 2 * M_PI * f_hz * i / kRate;
    ss += std::sin(w) * std::sin(w);
    sc += std::sin(w) * std::cos(w);
    cc += std::cos(w) * std::cos(w);
    xs += x[i] * std::sin(w);
    xc += x[i] * std::cos(w);
  }
  const double det = ss * cc - sc * sc;
  const double p = (xs * cc - xc * sc) / det, q = (xc * ss - xs * sc) / det;
  *amplitude = std::hypot(p, q);
  *phase = std::atan2(q, p);
}

TEST(FilterZeroLag, OneHertzPassesUnchangedWithoutLag) {
  const std::vector<double> x = Sine(1.0, 1000);
  const std::vector<double> y = FilterZeroLag(x, kRate, {});
  double ax, px, ay, py;
  Fit(x, 1.0, 0, 1000, &ax, &px);
  Fit(y, 1.0, 0, 1000, &ay, &py);
  EXPECT_LT(std::abs(ay / ax - 1), 0.01);
  EXPECT_LT(std::abs(py - px), 1e-3);  // rad: no lag (1 ms would be 6e-3)
  // The ends too (reflective padding): every sample within 1 %.
  for (int i = 0; i < 1000; ++i) EXPECT_NEAR(y[i], x[i], 0.01) << i;
}

TEST(FilterZeroLag, TwentyHertzIsCutByTwentyDecibels) {
  const std::vector<double> x = Sine(20.0, 1000);
  const std::vector<double> y = FilterZeroLag(x, kRate, {});
  double ax, px, ay, py;
  Fit(x, 20.0, 100, 900, &ax, &px);
  Fit(y, 20.0, 100, 900, &ay, &py);
  EXPECT_LT(20 * std::log10(ay / ax), -20.0);
  EXPECT_LT(ZeroLagGain({}, kRate, 20.0), 0.1);
  EXPECT_NEAR(ZeroLagGain({}, kRate, 6.0), 0.5, 1e-9);  // -6 dB at cutoff
}

TEST(FilterZeroLag, RunsAreFilteredApartAndGapsStayNaN) {
  std::vector<double> x(60, 2.0);
  for (int i = 30; i < 60; ++i) x[i] = 5.0;
  x[29] = NAN;
  x[45] = NAN;
  const std::vector<double> y = FilterZeroLag(x, kRate, {});
  EXPECT_TRUE(std::isnan(y[29]));
  EXPECT_TRUE(std::isnan(y[45]));
  // A step across a gap does not leak: each run is constant.
  for (int i = 0; i < 29; ++i) EXPECT_NEAR(y[i], 2.0, 1e-9) << i;
  for (int i = 30; i < 45; ++i) EXPECT_NEAR(y[i], 5.0, 1e-9) << i;
}

TEST(FilterZeroLag, DisabledKeepsTheSamples) {
  ButterworthOptions o;
  o.enabled = false;
  const std::vector<double> x = Sine(20.0, 50);
  EXPECT_EQ(FilterZeroLag(x, kRate, o), x);
}

TEST(ButterworthOptions, BadFieldsAreNamed) {
  ButterworthOptions o;
  o.order = 3;
  EXPECT_THROW(o.Check(kRate), InputError);
  o.order = 4;
  o.cutoff_hz = 60;
  try {
    o.Check(kRate);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cutoff_hz"), std::string::npos);
  }
}

}  // namespace
}  // namespace coplanar
