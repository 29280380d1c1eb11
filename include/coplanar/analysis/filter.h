#pragma once
// Zero-lag Butterworth low-pass, the gait-lab convention (Winter): a
// Butterworth of half the order run forward and backward, so the phase
// cancels and the magnitude is squared (-6 dB at the cutoff). Applied only
// within continuous runs of finite samples; each run is padded at both ends
// by its odd reflection so that the ends do not ring.
#include <vector>

#include "coplanar/core/trajectories.h"

namespace coplanar {

struct ButterworthOptions {
  bool enabled = true;     // false: --no-filter (exports use the raw points)
  double cutoff_hz = 6.0;  // Hz, below half the sampling rate
  // Order of the zero-lag filter (even, >= 2): a Butterworth of order/2
  // applied forward and backward. 4 is the gait-lab default.
  int order = 4;
  // Throws InputError naming the field; `rate_hz` is the sampling rate.
  void Check(double rate_hz) const;
};

// One second-order section (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2).
struct Biquad {
  double b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
};

// The sections of a digital Butterworth low-pass of `order` (bilinear
// transform, cutoff prewarped); a first-order section has b2 = a2 = 0.
std::vector<Biquad> DesignButterworthLowPass(int order, double cutoff_hz,
                                             double rate_hz);

// Magnitude of the zero-lag filter at `f_hz` (the single pass squared).
double ZeroLagGain(const ButterworthOptions& options, double rate_hz,
                   double f_hz);

// Filters each run of finite values of `x` on its own (NaN stays NaN; a
// run of one sample is kept as it is). Returns x unchanged when disabled.
std::vector<double> FilterZeroLag(const std::vector<double>& x, double rate_hz,
                                  const ButterworthOptions& options);

// Filters every coordinate of every joint's `world` points (and the camera
// points when `camera` is true) in place, run by run.
void FilterTrajectories(Trajectories3D* trajectories, double rate_hz,
                        const ButterworthOptions& options, bool camera = false);

}  // namespace coplanar
