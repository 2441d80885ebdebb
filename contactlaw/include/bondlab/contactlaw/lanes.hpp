#pragma once
// The arithmetic the base law's branch rules are written in (law.hpp, envelope.hpp), so that the
// same source runs on one contact (double, with bool masks) and on four contacts at once
// (Lanes4, with Mask4): a driver that computes contacts in SIMD lanes (the DEM's AVX2 kernel)
// calls the law's own rules instead of a hand copy of them.
//
// Lanes4 wraps a GCC/Clang vector extension (four doubles), not an instruction set's intrinsics:
// the compiler lowers its operations for the target of the function it is inlined into (256-bit
// AVX in an AVX2 kernel, two SSE2 halves elsewhere), so the law's headers need no target of their
// own. Every operation is the IEEE operation of each lane and a select picks bits, so a lane gets
// the bits the scalar code gets for the same contact (with the FMA contraction off, as bondlab's
// DEM builds are).

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>

namespace bondlab::contactlaw::lanes {

using Vector4 = double __attribute__((vector_size(32)));
using Bits4 = std::int64_t __attribute__((vector_size(32)));

// Four lanes of a comparison: all bits set where true.
struct Mask4 {
  Bits4 bits;
};
[[gnu::always_inline]] inline Mask4 operator|(const Mask4& a, const Mask4& b) { return {a.bits | b.bits}; }
[[gnu::always_inline]] inline Mask4 operator&(const Mask4& a, const Mask4& b) { return {a.bits & b.bits}; }

// Four doubles, one contact each.
struct Lanes4 {
  Vector4 v;
  Lanes4() = default;
  [[gnu::always_inline]] explicit Lanes4(double x) : v{x, x, x, x} {}
  [[gnu::always_inline]] Lanes4(const Vector4& x) : v(x) {}  // NOLINT(google-explicit-constructor)
};
[[gnu::always_inline]] inline Lanes4 operator+(const Lanes4& a, const Lanes4& b) { return a.v + b.v; }
[[gnu::always_inline]] inline Lanes4 operator-(const Lanes4& a, const Lanes4& b) { return a.v - b.v; }
[[gnu::always_inline]] inline Lanes4 operator*(const Lanes4& a, const Lanes4& b) { return a.v * b.v; }
[[gnu::always_inline]] inline Mask4 operator>(const Lanes4& a, const Lanes4& b) { return {a.v > b.v}; }
[[gnu::always_inline]] inline Mask4 operator>=(const Lanes4& a, const Lanes4& b) { return {a.v >= b.v}; }
[[gnu::always_inline]] inline Mask4 operator<(const Lanes4& a, const Lanes4& b) { return {a.v < b.v}; }

// The mask type of a value type: bool for double, Mask4 for Lanes4.
template <class V>
struct MaskOf {
  using type = bool;
};
template <>
struct MaskOf<Lanes4> {
  using type = Mask4;
};
template <class V>
using mask_t = typename MaskOf<V>::type;

// m ? a : b.
[[gnu::always_inline]] inline double select(bool m, double a, double b) { return m ? a : b; }
[[gnu::always_inline]] inline Lanes4 select(const Mask4& m, const Lanes4& a, const Lanes4& b) {
  return Lanes4(m.bits ? a.v : b.v);
}
// The sign bit of each lane.
inline constexpr Bits4 kSignBits = {INT64_MIN, INT64_MIN, INT64_MIN, INT64_MIN};
// |x| (std::fabs: the sign bit cleared).
[[gnu::always_inline]] inline double magnitude(double x) { return std::fabs(x); }
[[gnu::always_inline]] inline Lanes4 magnitude(const Lanes4& x) {
  return Lanes4(reinterpret_cast<Vector4>(reinterpret_cast<Bits4>(x.v) & ~kSignBits));
}
// |m| with the sign of s (std::copysign).
[[gnu::always_inline]] inline double with_sign_of(double m, double s) { return std::copysign(m, s); }
[[gnu::always_inline]] inline Lanes4 with_sign_of(const Lanes4& m, const Lanes4& s) {
  const Bits4 bits = (reinterpret_cast<Bits4>(m.v) & ~kSignBits) | (reinterpret_cast<Bits4>(s.v) & kSignBits);
  return Lanes4(reinterpret_cast<Vector4>(bits));
}
// std::max(a, b): (a < b) ? b : a, so that max(−0, +0) is −0 in lanes as in scalar code.
[[gnu::always_inline]] inline double larger(double a, double b) { return std::max(a, b); }
[[gnu::always_inline]] inline Lanes4 larger(const Lanes4& a, const Lanes4& b) { return select(a < b, b, a); }

}  // namespace bondlab::contactlaw::lanes
