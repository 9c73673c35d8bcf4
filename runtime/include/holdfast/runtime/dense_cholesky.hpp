#pragma once
/// @file
/// Updatable Cholesky factor A = RᵀR (R upper triangular, the leading `size`×`size` block of a
/// fixed-capacity column-major matrix): factorise, solve, append a row/column, delete one.
/// No heap, no temporaries: every inner operation is a dot product or an axpy over contiguous
/// column segments, so it vectorises and never needs Eigen's stack/heap scratch buffers.
///
/// Flops: size³/3 per factorisation, 2·size² per solve, O(size) per append (given R⁻ᵀc),
/// O(size²) per delete.
///
/// The matrix arguments are any column-major Eigen matrix with contiguous columns of fixed
/// length (the capacity): a fixed-size Matrix or a Map over a workspace array, passed as an
/// lvalue or as a temporary Map; vectors likewise.

#include <cmath>
#include <cstddef>
#include <type_traits>

#include <Eigen/Core>

#include "holdfast/runtime/detail/column_kernels.hpp"

namespace holdfast::runtime {

/// One-shot factorisation A = L Lᵀ in place, for a block gathered once (not updated): on entry
/// the lower triangle (diagonal included) of the leading size×size block holds A; on success it
/// holds L (size³/3 flops; the strict upper triangle is not touched). Right-looking, so the
/// inner loops are independent axpys over contiguous columns (no dependency chain). Returns
/// false when a pivot is not positive (not numerically positive definite, or NaN); a nearly
/// singular block shows up as a huge or non-finite solution, which the caller must reject.
template <typename Matrix>
[[nodiscard]] bool CholeskyLowerInPlace(Matrix&& a, int size) noexcept {
  using std::sqrt;
  using Scalar = typename std::decay_t<Matrix>::Scalar;
  constexpr int Capacity = std::decay_t<Matrix>::RowsAtCompileTime;
  Scalar* const data = a.data();
  for (int k = 0; k < size; ++k) {
    Scalar* const col_k = data + static_cast<std::ptrdiff_t>(k) * Capacity;
    const Scalar pivot = col_k[k];  // A_kk minus the updates of columns 0..k−1
    if (!(pivot > Scalar(0))) return false;
    const Scalar diagonal = sqrt(pivot);
    const Scalar inverse = Scalar(1) / diagonal;
    col_k[k] = diagonal;
    for (int i = k + 1; i < size; ++i) col_k[i] *= inverse;
    for (int j = k + 1; j < size; ++j) {
      Scalar* const col_j = data + static_cast<std::ptrdiff_t>(j) * Capacity;
      const Scalar ljk = col_k[j];
      for (int i = j; i < size; ++i) col_j[i] -= ljk * col_k[i];
    }
  }
  return true;
}

/// Solves L Lᵀ x = b in place with the factor of CholeskyLowerInPlace.
template <typename Matrix, typename Vector>
void CholeskyLowerSolveInPlace(const Matrix& l, int size, Vector&& b) noexcept {
  using Scalar = typename Matrix::Scalar;
  constexpr int Capacity = Matrix::RowsAtCompileTime;
  const Scalar* const data = l.data();
  for (int j = 0; j < size; ++j) {  // L y = b, column-oriented
    const Scalar* const col_j = data + static_cast<std::ptrdiff_t>(j) * Capacity;
    const Scalar yj = b(j) / col_j[j];
    b(j) = yj;
    for (int i = j + 1; i < size; ++i) b(i) -= yj * col_j[i];
  }
  for (int j = size - 1; j >= 0; --j) {  // Lᵀ x = y, dot products with contiguous columns
    const Scalar* const col_j = data + static_cast<std::ptrdiff_t>(j) * Capacity;
    Scalar sum = b(j);
    for (int i = j + 1; i < size; ++i) sum -= col_j[i] * b(i);
    b(j) = sum / col_j[j];
  }
}

/// Solves Rᵀ y = b in place (row-oriented: dot products of contiguous columns).
template <typename Matrix, typename Vector>
void CholeskyForwardInPlace(const Matrix& r, int size, Vector&& b) noexcept {
  for (int j = 0; j < size; ++j) b(j) = (b(j) - r.col(j).head(j).dot(b.head(j))) / r(j, j);
}

/// Solves R x = y in place (column-oriented: axpys of contiguous columns).
template <typename Matrix, typename Vector>
void CholeskyBackwardInPlace(const Matrix& r, int size, Vector&& y) noexcept {
  for (int j = size - 1; j >= 0; --j) {
    y(j) /= r(j, j);
    const typename Matrix::Scalar xj = y(j);
    y.head(j) -= xj * r.col(j).head(j);
  }
}

/// Grows the factor of A (size×size) to that of [A c; cᵀ d] given row = R⁻ᵀc (from
/// CholeskyForwardInPlace) and schur = d − ‖row‖² > 0. O(size). Requires size < Capacity.
template <typename Matrix, typename Vector, typename Scalar>
void CholeskyAppendInPlace(Matrix&& r, int size, const Vector& row, Scalar schur) noexcept {
  using std::sqrt;
  r.col(size).head(size) = row.head(size);
  r(size, size) = sqrt(schur);
}

/// Solves RᵀR x = b in place (b becomes x).
template <typename Matrix, typename Vector>
void CholeskySolveInPlace(const Matrix& r, int size, Vector&& b) noexcept {
  CholeskyForwardInPlace(r, size, b);
  CholeskyBackwardInPlace(r, size, b);
}

/// Removes row and column k of A from its factor (size×size → (size−1)×(size−1)) with Givens
/// rotations: O(size²) instead of a refactorisation. `on_rotation(p, c, s)` is called for each
/// rotation G_p of rows (p, p+1) (R ← G_p R); apply it to the columns p, p+1 of any companion
/// matrix B (B ← B G_pᵀ: col_p ← c·col_p + s·col_{p+1}, col_{p+1} ← c·col_{p+1} − s·col_p) to
/// keep, e.g., P = C R⁻¹ consistent (RotateColumns does exactly that).
template <typename Matrix, typename OnRotation>
void CholeskyDeleteInPlace(Matrix&& r, int size, int k, OnRotation&& on_rotation) noexcept {
  using std::sqrt;
  using Scalar = typename std::decay_t<Matrix>::Scalar;
  for (int col = k; col + 1 < size; ++col) r.col(col).head(col + 2) = r.col(col + 1).head(col + 2);
  // Columns k … size−2 are now upper Hessenberg; rotate rows (p, p+1) to clear r(p+1, p).
  for (int p = k; p + 1 < size; ++p) {
    const Scalar a = r(p, p);
    const Scalar b = r(p + 1, p);
    const Scalar norm = sqrt(a * a + b * b);
    const Scalar c = a / norm;
    const Scalar s = b / norm;
    r(p, p) = norm;
    r(p + 1, p) = Scalar(0);
    for (int col = p + 1; col + 1 < size; ++col) {
      const Scalar x = r(p, col);
      const Scalar y = r(p + 1, col);
      r(p, col) = c * x + s * y;
      r(p + 1, col) = c * y - s * x;
    }
    on_rotation(p, c, s);
  }
}

/// B ← B G_pᵀ on columns p, p+1 over the first `rows` rows (see CholeskyDeleteInPlace): the
/// box solver's detail::RotateColumnPair on B's storage.
template <typename Matrix, typename Scalar>
void RotateColumns(Matrix&& b, int rows, int p, Scalar c, Scalar s) noexcept {
  using Plain = std::decay_t<Matrix>;
  // Contiguous columns: column-major with unit inner stride, or a single row (Eigen stores a
  // 1×n matrix row-major: its "columns" are then single entries colStride() apart).
  static_assert((!Plain::IsRowMajor && Plain::InnerStrideAtCompileTime == 1) || Plain::RowsAtCompileTime == 1,
                "RotateColumns: for column-major matrices with contiguous columns");
  detail::RotateColumnPair(&b.coeffRef(0, p), static_cast<std::ptrdiff_t>(b.colStride()), rows, c, s);
}

}  // namespace holdfast::runtime
