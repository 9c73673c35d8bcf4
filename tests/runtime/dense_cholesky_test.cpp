// The updatable Cholesky factor: append, delete (with the companion basis), solves.
#include <memory>
#include <random>
#include <vector>

#include <doctest/doctest.h>

#include <Eigen/Cholesky>

#include "holdfast/runtime/dense_cholesky.hpp"

namespace holdfast::runtime {
namespace {

constexpr int kCap = 12;
using Matrix = Eigen::Matrix<double, kCap, kCap>;
using Vector = Eigen::Matrix<double, kCap, 1>;

TEST_CASE("Cholesky append, delete and solve agree with a fresh factorisation") {
  std::mt19937 rng(17);
  std::normal_distribution<double> normal(0.0, 1.0);
  Matrix g;
  for (int j = 0; j < kCap; ++j)
    for (int i = 0; i < kCap; ++i) g(i, j) = normal(rng);
  const Matrix a = g * g.transpose() + 0.1 * Matrix::Identity();  // SPD, cond ≈ 1e3
  const Matrix c = Matrix::Identity();                             // companion: P = C R⁻¹ = R⁻¹

  // Build the factor of the whole matrix by appends.
  Matrix r = Matrix::Zero();
  for (int size = 0; size < kCap; ++size) {
    Vector row = a.col(size);
    CholeskyForwardInPlace(r, size, row);
    const double schur = a(size, size) - row.head(size).squaredNorm();
    REQUIRE(schur > 0);
    CholeskyAppendInPlace(r, size, row, schur);
  }
  const Matrix reference = a.llt().matrixU();
  CHECK((r.triangularView<Eigen::Upper>().toDenseMatrix() - reference).norm() <= 1e-12 * reference.norm());

  Vector b;
  for (int i = 0; i < kCap; ++i) b(i) = normal(rng);
  Vector x = b;
  CholeskySolveInPlace(r, kCap, x);
  CHECK((a * x - b).norm() <= 1e-10 * b.norm());

  // Delete rows/columns one at a time; compare with the factor of the remaining submatrix and
  // check that the rotated basis stays P = C_{:,kept} R⁻¹.
  std::vector<int> kept;
  for (int i = 0; i < kCap; ++i) kept.push_back(i);
  Matrix basis = c * r.triangularView<Eigen::Upper>().solve(Matrix::Identity());  // C R⁻¹
  int size = kCap;
  for (const int victim : {3, 0, 7, 5}) {
    const int k = victim < size ? victim : size - 1;
    CholeskyDeleteInPlace(r, size, k, [&](int p, double cosine, double sine) { RotateColumns(basis, kCap, p, cosine, sine); });
    kept.erase(kept.begin() + k);
    --size;
    Eigen::MatrixXd sub(size, size), csub(kCap, size);
    for (int q = 0; q < size; ++q) {
      csub.col(q) = c.col(kept[static_cast<std::size_t>(q)]);
      for (int p = 0; p < size; ++p) sub(p, q) = a(kept[static_cast<std::size_t>(p)], kept[static_cast<std::size_t>(q)]);
    }
    const Eigen::MatrixXd fresh = sub.llt().matrixU();
    const Eigen::MatrixXd mine = r.topLeftCorner(size, size).triangularView<Eigen::Upper>();
    CAPTURE(size);
    CHECK((mine - fresh).norm() <= 1e-11 * fresh.norm());
    const Eigen::MatrixXd p = csub * fresh.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(size, size));
    CHECK((basis.leftCols(size) - p).norm() <= 1e-10 * p.norm());
  }
}

}  // namespace
}  // namespace holdfast::runtime
