#pragma once
/// @file
/// The products an active-set iteration spends its time in, shared by the box solver's
/// Phase 2 (box_qp_active_set.hpp) and the rows solver (rows_qp.hpp): z = T r with T upper
/// triangular, and y −= C r over the first columns of a column-major matrix. Both run as axpys,
/// four columns per pass, every sum taken k = 0, 1, 2, … whatever the SIMD width, so scalar and
/// vector builds (and the onboard targets) agree bit for bit.

#include <cstddef>

namespace holdfast::runtime::detail {

/// z = T r over the leading a×a block of the upper-triangular T (column-major, leading dimension
/// ld; its strict lower triangle must hold exact zeros). z has a entries.
template <typename Scalar>
inline void UpperTriangularTimes(const Scalar* t, std::ptrdiff_t ld, const Scalar* r, int a, Scalar* z) noexcept {
  for (int i = 0; i < a; ++i) z[i] = Scalar(0);
  int k = 0;
  for (; k + 4 <= a; k += 4) {
    const Scalar* const t0 = t + static_cast<std::ptrdiff_t>(k) * ld;
    const Scalar* const t1 = t0 + ld;
    const Scalar* const t2 = t1 + ld;
    const Scalar* const t3 = t2 + ld;
    const Scalar r0 = r[k], r1 = r[k + 1], r2 = r[k + 2], r3 = r[k + 3];
    // Rows ≥ k + 4 of these columns are exact zeros (T upper triangular): skipping them changes
    // no bit of the result and halves the work.
    for (int i = 0; i < k + 4; ++i) z[i] = z[i] + r0 * t0[i] + r1 * t1[i] + r2 * t2[i] + r3 * t3[i];
  }
  for (; k < a; ++k) {
    const Scalar* const tk = t + static_cast<std::ptrdiff_t>(k) * ld;
    const Scalar rk = r[k];
    for (int i = 0; i <= k; ++i) z[i] += rk * tk[i];
  }
}

/// y −= C r for the first a columns of C (n rows, column-major, leading dimension ld).
template <typename Scalar>
inline void SubtractColumnsTimes(const Scalar* columns, std::ptrdiff_t ld, int n, const Scalar* r, int a,
                                 Scalar* y) noexcept {
  int k = 0;
  for (; k + 4 <= a; k += 4) {
    const Scalar* const c0 = columns + static_cast<std::ptrdiff_t>(k) * ld;
    const Scalar* const c1 = c0 + ld;
    const Scalar* const c2 = c1 + ld;
    const Scalar* const c3 = c2 + ld;
    const Scalar r0 = r[k], r1 = r[k + 1], r2 = r[k + 2], r3 = r[k + 3];
    for (int i = 0; i < n; ++i) y[i] = y[i] - r0 * c0[i] - r1 * c1[i] - r2 * c2[i] - r3 * c3[i];
  }
  for (; k < a; ++k) {
    const Scalar* const ck = columns + static_cast<std::ptrdiff_t>(k) * ld;
    const Scalar rk = r[k];
    for (int i = 0; i < n; ++i) y[i] -= rk * ck[i];
  }
}

/// B ← B G_pᵀ on two neighbouring columns x = col_p, y = col_{p+1} (column-major, leading
/// dimension ld, so y = x + ld) over their first `rows` entries: x ← c·x + s·y, y ← c·y − s·x.
template <typename Scalar>
inline void RotateColumnPair(Scalar* x, std::ptrdiff_t ld, int rows, Scalar c, Scalar s) noexcept {
  Scalar* const y = x + ld;
  for (int i = 0; i < rows; ++i) {
    const Scalar xi = x[i];
    const Scalar yi = y[i];
    x[i] = c * xi + s * yi;
    y[i] = c * yi - s * xi;
  }
}

}  // namespace holdfast::runtime::detail
