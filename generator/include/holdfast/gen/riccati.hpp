#pragma once
/// @file
/// The stabilising solution P of the discrete algebraic Riccati equation
///
///   P = AᵀPA − AᵀPB (R + BᵀPB)⁻¹ BᵀPA + Q
///
/// and the LQR gain K = −(R + BᵀPB)⁻¹ BᵀPA of u = K x (thesis eqs. 3.13–3.14: with this K,
/// P satisfies P − (A + BK)ᵀP(A + BK) = Q + KᵀRK).
///
/// @throws std::invalid_argument if (A, B) is not stabilisable (the message names the mode),
///         or R is not symmetric positive definite.

#include <complex>

#include <Eigen/Core>

namespace holdfast::gen {

struct RiccatiSolution {
  Eigen::MatrixXd cost;      ///< P
  Eigen::MatrixXd gain;      ///< K
  double relative_residual;  ///< ‖residual‖_F / ‖P‖_F
};

RiccatiSolution SolveDiscreteRiccati(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                                     const Eigen::MatrixXd& R);

/// The Riccati residual AᵀPA − P − AᵀPB (R + BᵀPB)⁻¹ BᵀPA + Q.
Eigen::MatrixXd RiccatiResidual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                                const Eigen::MatrixXd& R, const Eigen::MatrixXd& P);

/// Index of the first mode of A with |λ| ≥ 1 that B cannot reach (PBH test), or -1 when
/// (A, B) is stabilisable. `eigenvalue` receives the mode's eigenvalue, `dominant_state` the
/// state with the largest share of the unreachable direction (left null vector of [A − λI, B]).
int FindUnstabilisableMode(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, std::complex<double>* eigenvalue,
                           int* dominant_state);

}  // namespace holdfast::gen
