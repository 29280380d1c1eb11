#include "coplanar/analysis/filter.h"

#include <algorithm>
#include <cmath>
#include <complex>

#include "coplanar/core/error.h"

namespace coplanar {

void ButterworthOptions::Check(double rate_hz) const {
  if (!enabled) return;
  if (order < 2 || order % 2 != 0 || order > 16) {
    ThrowBadOption("ButterworthOptions.order", order,
                   "must be even and in [2, 16] (zero-lag: forward and "
                   "backward passes of order/2)");
  }
  if (!(cutoff_hz > 0) || !std::isfinite(cutoff_hz)) {
    ThrowBadOption("ButterworthOptions.cutoff_hz", cutoff_hz, "must be > 0 Hz");
  }
  if (rate_hz > 0 && !(cutoff_hz < 0.5 * rate_hz)) {
    ThrowBadOption("ButterworthOptions.cutoff_hz", cutoff_hz,
                   "must be below half the frame rate (" +
                       std::to_string(0.5 * rate_hz) + " Hz)");
  }
}

std::vector<Biquad> DesignButterworthLowPass(int order, double cutoff_hz,
                                             double rate_hz) {
  // Prewarped analogue cutoff of the bilinear transform.
  const double k = std::tan(M_PI * cutoff_hz / rate_hz);
  std::vector<Biquad> sections;
  for (int i = 0; i < order / 2; ++i) {
    // Pole pair at angle (2i+1) pi / (2 order) from the imaginary axis.
    const double q = 1.0 / (2.0 * std::sin((2 * i + 1) * M_PI / (2.0 * order)));
    const double norm = 1.0 / (1.0 + k / q + k * k);
    Biquad s;
    s.b0 = k * k * norm;
    s.b1 = 2 * s.b0;
    s.b2 = s.b0;
    s.a1 = 2 * (k * k - 1) * norm;
    s.a2 = (1 - k / q + k * k) * norm;
    sections.push_back(s);
  }
  if (order % 2 == 1) {
    const double norm = 1.0 / (1.0 + k);
    Biquad s;
    s.b0 = k * norm;
    s.b1 = s.b0;
    s.a1 = (k - 1) * norm;
    sections.push_back(s);
  }
  return sections;
}

double ZeroLagGain(const ButterworthOptions& options, double rate_hz,
                   double f_hz) {
  if (!options.enabled) return 1.0;
  const std::complex<double> z1 =
      std::polar(1.0, -2 * M_PI * f_hz / rate_hz);  // z^-1
  std::complex<double> h = 1.0;
  for (const Biquad& s : DesignButterworthLowPass(options.order / 2,
                                                  options.cutoff_hz, rate_hz)) {
    h *= (s.b0 + s.b1 * z1 + s.b2 * z1 * z1) /
         (1.0 + s.a1 * z1 + s.a2 * z1 * z1);
  }
  return std::norm(h);  // |H|^2: forward and backward
}

namespace {

// One pass through the sections (direct form II transposed), starting in
// the steady state of a constant input equal to the first sample: the
// first sample is subtracted and added back, so the state starts at zero.
void Pass(const std::vector<Biquad>& sections, std::vector<double>* x) {
  if (x->empty()) return;
  const double offset = x->front();
  for (double& v : *x) v -= offset;
  for (const Biquad& s : sections) {
    double z1 = 0, z2 = 0;
    for (double& v : *x) {
      const double y = s.b0 * v + z1;
      z1 = s.b1 * v - s.a1 * y + z2;
      z2 = s.b2 * v - s.a2 * y;
      v = y;
    }
  }
  for (double& v : *x) v += offset;
}

void FilterRun(const std::vector<Biquad>& sections, int pad_wanted,
               const double* in, int n, double* out) {
  if (n < 2) {
    std::copy(in, in + n, out);
    return;
  }
  const int pad = std::min(n - 1, pad_wanted);
  std::vector<double> x;
  x.reserve(n + 2 * pad);
  // Odd reflection about the end samples: continues the slope.
  for (int k = pad; k >= 1; --k) x.push_back(2 * in[0] - in[k]);
  x.insert(x.end(), in, in + n);
  for (int k = 1; k <= pad; ++k) x.push_back(2 * in[n - 1] - in[n - 1 - k]);
  Pass(sections, &x);
  std::reverse(x.begin(), x.end());
  Pass(sections, &x);
  std::reverse(x.begin(), x.end());
  std::copy(x.begin() + pad, x.begin() + pad + n, out);
}

}  // namespace

std::vector<double> FilterZeroLag(const std::vector<double>& x, double rate_hz,
                                  const ButterworthOptions& options) {
  if (!options.enabled) return x;
  options.Check(rate_hz);
  const auto sections =
      DesignButterworthLowPass(options.order / 2, options.cutoff_hz, rate_hz);
  // Padding of a few cutoff periods: the start transient dies out in it.
  const int pad =
      static_cast<int>(std::ceil(2.0 * rate_hz / options.cutoff_hz));
  std::vector<double> y(x.size(), NAN);
  const int n = static_cast<int>(x.size());
  int i = 0;
  while (i < n) {
    if (!std::isfinite(x[i])) {
      ++i;
      continue;
    }
    int j = i;
    while (j < n && std::isfinite(x[j])) ++j;
    FilterRun(sections, pad, x.data() + i, j - i, y.data() + i);
    i = j;
  }
  return y;
}

namespace {
void FilterPoints(std::vector<Eigen::Vector3d>* points, double rate_hz,
                  const ButterworthOptions& options) {
  const size_t n = points->size();
  for (int c = 0; c < 3; ++c) {
    std::vector<double> x(n);
    // A point is a run member only when all three coordinates are finite.
    for (size_t i = 0; i < n; ++i) {
      x[i] = (*points)[i].allFinite() ? (*points)[i][c] : NAN;
    }
    const std::vector<double> y = FilterZeroLag(x, rate_hz, options);
    for (size_t i = 0; i < n; ++i) (*points)[i][c] = y[i];
  }
}
}  // namespace

void FilterTrajectories(Trajectories3D* t, double rate_hz,
                        const ButterworthOptions& options, bool camera) {
  if (!options.enabled) return;
  options.Check(rate_hz);
  for (JointTrajectory& j : t->joints) {
    if (!j.world.empty()) FilterPoints(&j.world, rate_hz, options);
    if (camera) FilterPoints(&j.camera, rate_hz, options);
  }
}

}  // namespace coplanar
