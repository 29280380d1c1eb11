#pragma once
// Forward-mode automatic differentiation with a fixed number of partial
// derivatives: a value and its gradient, for the exact Jacobian of the
// refinement's residuals (fixed size, so no heap allocation).
#include <Eigen/Core>
#include <cmath>

namespace coplanar {

template <int N>
struct Jet {
  using Vec = Eigen::Matrix<double, N, 1>;
  double a = 0.0;       // value
  Vec v = Vec::Zero();  // partial derivatives

  Jet() = default;
  Jet(double value) : a(value) {}  // NOLINT: constants mix freely
  Jet(double value, int index) : a(value) { v[index] = 1.0; }
  Jet(double value, const Vec& derivative) : a(value), v(derivative) {}
};

template <int N>
inline Jet<N> operator+(const Jet<N>& x, const Jet<N>& y) {
  return {x.a + y.a, x.v + y.v};
}
template <int N>
inline Jet<N> operator-(const Jet<N>& x, const Jet<N>& y) {
  return {x.a - y.a, x.v - y.v};
}
template <int N>
inline Jet<N> operator-(const Jet<N>& x) {
  return {-x.a, -x.v};
}
template <int N>
inline Jet<N> operator*(const Jet<N>& x, const Jet<N>& y) {
  return {x.a * y.a, y.a * x.v + x.a * y.v};
}
template <int N>
inline Jet<N> operator/(const Jet<N>& x, const Jet<N>& y) {
  const double inv = 1.0 / y.a;
  const double q = x.a * inv;
  return {q, (x.v - q * y.v) * inv};
}
template <int N>
inline Jet<N> operator+(const Jet<N>& x, double s) {
  return {x.a + s, x.v};
}
template <int N>
inline Jet<N> operator+(double s, const Jet<N>& x) {
  return {x.a + s, x.v};
}
template <int N>
inline Jet<N> operator-(const Jet<N>& x, double s) {
  return {x.a - s, x.v};
}
template <int N>
inline Jet<N> operator-(double s, const Jet<N>& x) {
  return {s - x.a, -x.v};
}
template <int N>
inline Jet<N> operator*(const Jet<N>& x, double s) {
  return {x.a * s, x.v * s};
}
template <int N>
inline Jet<N> operator*(double s, const Jet<N>& x) {
  return {x.a * s, x.v * s};
}
template <int N>
inline Jet<N> operator/(const Jet<N>& x, double s) {
  const double inv = 1.0 / s;
  return {x.a * inv, x.v * inv};
}
template <int N>
inline Jet<N> operator/(double s, const Jet<N>& x) {
  const double inv = 1.0 / x.a;
  const double q = s * inv;
  return {q, (-q * inv) * x.v};
}
template <int N>
inline Jet<N> sqrt(const Jet<N>& x) {
  const double r = std::sqrt(x.a);
  return {r, x.v * (0.5 / r)};
}
template <int N>
inline Jet<N> sin(const Jet<N>& x) {
  return {std::sin(x.a), x.v * std::cos(x.a)};
}
template <int N>
inline Jet<N> cos(const Jet<N>& x) {
  return {std::cos(x.a), x.v * (-std::sin(x.a))};
}

inline double ValueOf(double x) { return x; }
template <int N>
inline double ValueOf(const Jet<N>& x) {
  return x.a;
}

}  // namespace coplanar
