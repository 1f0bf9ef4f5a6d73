// Jet<N, H>: forward-mode automatic differentiation with a fixed number N of inputs.
// Carries the value, the gradient (N) and, if H, the full Hessian (N x N) of a scalar function.
// Fixed sizes, no allocation: used inside solver callbacks on small blocks (<= ~16 inputs).
//
//   c = a * b        -> ∇c = a ∇b + b ∇a,   ∇²c = a ∇²b + b ∇²a + ∇a ∇bᵀ + ∇b ∇aᵀ
//   c = f(a)         -> ∇c = f'(a) ∇a,      ∇²c = f'(a) ∇²a + f''(a) ∇a ∇aᵀ
#pragma once

#include <array>
#include <cmath>

namespace bbq {

template <int N, bool H = true>
struct Jet {
  double v = 0.0;
  std::array<double, N> g{};
  std::array<double, (H ? N * N : 1)> h{};

  Jet() = default;
  Jet(double value) : v(value) {}  // NOLINT: constants promote implicitly
  static Jet Variable(double value, int i) {
    Jet j(value);
    j.g[i] = 1.0;
    return j;
  }
  double hess(int i, int k) const { return h[i * N + k]; }

  Jet& operator+=(const Jet& b) {
    v += b.v;
    for (int i = 0; i < N; ++i) g[i] += b.g[i];
    if constexpr (H)
      for (int i = 0; i < N * N; ++i) h[i] += b.h[i];
    return *this;
  }
  Jet& operator-=(const Jet& b) {
    v -= b.v;
    for (int i = 0; i < N; ++i) g[i] -= b.g[i];
    if constexpr (H)
      for (int i = 0; i < N * N; ++i) h[i] -= b.h[i];
    return *this;
  }
  Jet& operator*=(double s) {
    v *= s;
    for (int i = 0; i < N; ++i) g[i] *= s;
    if constexpr (H)
      for (int i = 0; i < N * N; ++i) h[i] *= s;
    return *this;
  }
  Jet& operator+=(double s) {
    v += s;
    return *this;
  }
};

// c = f(a) with f(a.v) = f0, f'(a.v) = f1, f''(a.v) = f2.
template <int N, bool H>
Jet<N, H> Chain(const Jet<N, H>& a, double f0, double f1, double f2) {
  Jet<N, H> c;
  c.v = f0;
  for (int i = 0; i < N; ++i) c.g[i] = f1 * a.g[i];
  if constexpr (H)
    for (int i = 0; i < N; ++i)
      for (int k = 0; k < N; ++k) c.h[i * N + k] = f1 * a.h[i * N + k] + f2 * a.g[i] * a.g[k];
  return c;
}

template <int N, bool H>
Jet<N, H> operator+(Jet<N, H> a, const Jet<N, H>& b) { return a += b; }
template <int N, bool H>
Jet<N, H> operator-(Jet<N, H> a, const Jet<N, H>& b) { return a -= b; }
template <int N, bool H>
Jet<N, H> operator-(Jet<N, H> a) { return a *= -1.0; }
template <int N, bool H>
Jet<N, H> operator+(Jet<N, H> a, double s) { return a += s; }
template <int N, bool H>
Jet<N, H> operator+(double s, Jet<N, H> a) { return a += s; }
template <int N, bool H>
Jet<N, H> operator-(Jet<N, H> a, double s) { return a += -s; }
template <int N, bool H>
Jet<N, H> operator-(double s, Jet<N, H> a) { return (a *= -1.0) += s; }
template <int N, bool H>
Jet<N, H> operator*(Jet<N, H> a, double s) { return a *= s; }
template <int N, bool H>
Jet<N, H> operator*(double s, Jet<N, H> a) { return a *= s; }
template <int N, bool H>
Jet<N, H> operator/(Jet<N, H> a, double s) { return a *= 1.0 / s; }

template <int N, bool H>
Jet<N, H> operator*(const Jet<N, H>& a, const Jet<N, H>& b) {
  Jet<N, H> c;
  c.v = a.v * b.v;
  for (int i = 0; i < N; ++i) c.g[i] = a.v * b.g[i] + b.v * a.g[i];
  if constexpr (H)
    for (int i = 0; i < N; ++i)
      for (int k = 0; k < N; ++k)
        c.h[i * N + k] = a.v * b.h[i * N + k] + b.v * a.h[i * N + k] + a.g[i] * b.g[k] +
                         b.g[i] * a.g[k];
  return c;
}

template <int N, bool H>
Jet<N, H> operator/(const Jet<N, H>& a, const Jet<N, H>& b) {
  const double inv = 1.0 / b.v;
  return a * Chain(b, inv, -inv * inv, 2.0 * inv * inv * inv);
}
template <int N, bool H>
Jet<N, H> operator/(double s, const Jet<N, H>& b) {
  const double inv = 1.0 / b.v;
  return Chain(b, s * inv, -s * inv * inv, 2.0 * s * inv * inv * inv);
}

template <int N, bool H>
Jet<N, H> sin(const Jet<N, H>& a) {
  const double s = std::sin(a.v), c = std::cos(a.v);
  return Chain(a, s, c, -s);
}
template <int N, bool H>
Jet<N, H> cos(const Jet<N, H>& a) {
  const double s = std::sin(a.v), c = std::cos(a.v);
  return Chain(a, c, -s, -c);
}
template <int N, bool H>
Jet<N, H> sqrt(const Jet<N, H>& a) {
  const double r = std::sqrt(a.v);
  return Chain(a, r, 0.5 / r, -0.25 / (r * a.v));
}

// Value of a double or a Jet (for code templated on the scalar type).
inline double Value(double x) { return x; }
template <int N, bool H>
double Value(const Jet<N, H>& x) { return x.v; }

}  // namespace bbq
