// No heap allocation inside SolveBoxQp: this executable replaces the global operator new/delete
// (all forms) and the C allocation functions (glibc, forwarding to __libc_*), counting every call.
// Eigen allocates through std::malloc / posix_memalign, the standard library through operator new;
// Eigen's alloca scratch buffers are counted as well (eigen_alloca_counter.hpp).
#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>
#include <random>
#include <vector>

#include <doctest/doctest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "../../bench/qp_instances.hpp"
#include "holdfast/runtime/box_qp.hpp"
#include "holdfast/runtime/estimator.hpp"
#include "holdfast/runtime/rows_qp.hpp"
#include "random_box_qp.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// Every Eigen stack scratch buffer (see eigen_alloca_counter.hpp) counts as an allocation.
void HoldfastCountEigenAlloca() noexcept { g_allocations.fetch_add(1, std::memory_order_relaxed); }

// Under AddressSanitizer the C allocation functions belong to the sanitizer's runtime: replacing
// them with forwards to glibc's would hand ASan-shadowed pointers to glibc's free (a crash at
// start-up), so the sanitizer build counts operator new and Eigen's scratch buffers only.
#if defined(__SANITIZE_ADDRESS__)
#define HOLDFAST_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define HOLDFAST_UNDER_ASAN 1
#endif
#endif
#ifndef HOLDFAST_UNDER_ASAN
#define HOLDFAST_UNDER_ASAN 0
#endif

#if defined(__GLIBC__) && !HOLDFAST_UNDER_ASAN
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void* malloc(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(count, size);
}
void* realloc(void* ptr, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(ptr, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  *out = __libc_memalign(alignment, size);
  return *out != nullptr ? 0 : 12;  // ENOMEM
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, size);
}
}
#define HOLDFAST_COUNTS_MALLOC 1
#else
#define HOLDFAST_COUNTS_MALLOC 0
#endif

void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size > 0 ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size > 0 ? size : 1);
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept { return operator new(size, tag); }
void* operator new(std::size_t size, std::align_val_t alignment) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  void* p = nullptr;
  const std::size_t a = static_cast<std::size_t>(alignment) < sizeof(void*) ? sizeof(void*) : static_cast<std::size_t>(alignment);
  if (posix_memalign(&p, a, size > 0 ? size : 1) == 0) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size, std::align_val_t alignment) { return operator new(size, alignment); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace holdfast::runtime {
namespace {

TEST_CASE("allocation counter: sees operator new and malloc (malloc not under ASan)") {
  const long before = g_allocations.load();
  auto p = std::make_unique<int>(1);
  CHECK(g_allocations.load() == before + 1 + HOLDFAST_COUNTS_MALLOC);  // new → malloc
  void* raw = std::malloc(16);
  CHECK(g_allocations.load() == before + 1 + 2 * HOLDFAST_COUNTS_MALLOC);
  std::free(raw);
}

template <typename Scalar>
void CheckNoAllocation(const qp_data::QpInstance& qp, const qp_data::QpOffline& off,
                       BoxQpSettings<Scalar> settings) {
  using Vector = Eigen::Matrix<Scalar, 60, 1>;
  using Matrix = Eigen::Matrix<Scalar, 60, 60>;
  const auto h = std::make_unique<Matrix>(off.hessian.cast<Scalar>());
  const auto m = std::make_unique<Matrix>(off.inverse_hessian.cast<Scalar>());
  const auto data = MakeBoxQpData<Scalar, 60>(h->data(), m->data(), Scalar(off.min_eigenvalue * 0.99),
                                              Scalar(off.max_eigenvalue * 1.01), Scalar(off.hessian_norm));
  auto workspace = std::make_unique<BoxQpWorkspace<Scalar, 60>>();
  const Vector f = qp.linear.cast<Scalar>(), lb = qp.lower.cast<Scalar>(), ub = qp.upper.cast<Scalar>();
  Vector warm = qp.solution.cast<Scalar>();
  warm.head(54) = warm.tail(54).eval();
  const Vector minimiser = -(*m * f);
  Vector u;
  const long before = g_allocations.load();
  const SolveInfo cold = SolveBoxQp<Scalar, 60>(data, f, lb, ub, nullptr, settings, *workspace, u);
  const SolveInfo shifted = SolveBoxQp<Scalar, 60>(data, f, lb, ub, WarmStart<Scalar, 60>(warm), settings, *workspace, u);
  const SolveInfo from_minimiser =
      SolveBoxQpFromMinimiser<Scalar, 60>(data, minimiser, lb, ub, nullptr, settings, *workspace, u);
  const SolveInfo from_minimiser_shifted =
      SolveBoxQpFromMinimiser<Scalar, 60>(data, minimiser, lb, ub, WarmStart<Scalar, 60>(warm), settings, *workspace, u);
  const long after = g_allocations.load();
  CHECK(after == before);
  CHECK(cold.status != SolveStatus::kInvalidInput);
  CHECK(shifted.status != SolveStatus::kInvalidInput);
  CHECK(from_minimiser.status != SolveStatus::kInvalidInput);
  CHECK(from_minimiser_shifted.status != SolveStatus::kInvalidInput);
}

template <typename Scalar, int Nx>
void CheckEstimatorNoAllocation() {
  using Model = EstimatorModel<Scalar, Nx, 8, 6>;
  using Workspace = EstimatorWorkspace<Scalar, Nx, 8, 6, 5>;
  std::vector<Scalar> a(Nx * Nx, Scalar(0)), b(Nx * 8, Scalar(0.01)), w(Nx * 6, Scalar(0.002)), e(Nx, Scalar(0)), q(Nx * Nx, Scalar(0)),
      p0(Nx, Scalar(0.01));
  for (int i = 0; i < Nx; ++i) {
    a[static_cast<size_t>(i * Nx + i)] = Scalar(0.99);
    q[static_cast<size_t>(i * Nx + i)] = Scalar(1e-4);
  }
  const Model model{a.data(), b.data(), w.data(), e.data(), q.data(), p0.data(), Scalar(0)};
  const auto workspace = std::make_unique<Workspace>();
  EstimatorReset(model, Workspace::Vector::Zero(), *workspace);
  const Eigen::Matrix<Scalar, 8, 1> input = Eigen::Matrix<Scalar, 8, 1>::Constant(Scalar(1));
  const Eigen::Matrix<Scalar, 6, 1> preview = Eigen::Matrix<Scalar, 6, 1>::Constant(Scalar(2));
  Reading<Scalar> readings[3] = {{0, Scalar(0.1), Scalar(1e-4), 0}, {4, Scalar(0.01), Scalar(1e-4), 0}, {1, Scalar(0.2), Scalar(1e-2), 3}};
  const long before = g_allocations.load();
  int fused = 0;
  for (int k = 0; k < 20; ++k) {
    fused += EstimatorUpdate(model, readings, 3, *workspace).fused;  // from k = 3 on, one reading 3 samples late (a replay)
    static_cast<void>(EstimatorPredict(model, input, preview, *workspace));
  }
  CHECK(g_allocations.load() == before);
  CHECK(fused == 20 * 2 + 17);
}

TEST_CASE("Estimator: no heap allocation in its update (with replays) and prediction, double and float") {
  CheckEstimatorNoAllocation<double, 12>();
  CheckEstimatorNoAllocation<float, 18>();
}

TEST_CASE("SolveBoxQp, SolveBoxQpFromMinimiser: no heap allocation in any phase, double and float") {
  const auto all = qp_data::LoadAllQpInstances(std::string(HOLDFAST_TEST_DATA_DIR) + "/qp");
  REQUIRE(all.size() == 50);
  const auto off = qp_data::ComputeOffline(all.front().hessian);
  BoxQpSettings<double> forced;  // Phase 3 with Newton attempts
  forced.max_newton_iterations = 40;
  forced.newton_attempt_period = 5;
  BoxQpSettings<double> gradient_only;
  gradient_only.max_newton_iterations = 0;
  for (const auto& qp : all) {
    if (qp.name != "pitch_c100_t09.20" && qp.name != "stress_t00.00" && qp.name != "stress_t01.80") continue;
    CAPTURE(qp.name);
    CheckNoAllocation<double>(qp, off, BoxQpSettings<double>{});
    CheckNoAllocation<double>(qp, off, forced);
    CheckNoAllocation<double>(qp, off, gradient_only);
    CheckNoAllocation<float>(qp, off, BoxQpSettings<float>{});
  }
}

template <typename Scalar>
void CheckRowsNoAllocation(const qp_data::QpInstance& qp) {
  constexpr int kRows = 20;
  const Eigen::MatrixXd m = Eigen::LLT<Eigen::MatrixXd>(qp.hessian).solve(Eigen::MatrixXd::Identity(60, 60));
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> g_double(kRows, 60);
  for (int k = 0; k < kRows * 60; ++k) g_double.data()[k] = normal(rng);
  const Eigen::MatrixXd mg_double = m * g_double.transpose();
  const Eigen::MatrixXd gram_double = g_double * mg_double;
  std::vector<Scalar> gram(kRows * kRows);
  for (int k = 0; k < kRows * kRows; ++k) gram[static_cast<size_t>(k)] = static_cast<Scalar>(gram_double.data()[k]);
  std::vector<Scalar> h(60 * 60), mv(60 * 60), g(kRows * 60), mg(kRows * 60), row_lower(kRows), row_upper(kRows), f(60), lb(60),
      ub(60), u(60);
  for (int k = 0; k < 60 * 60; ++k) {
    h[static_cast<size_t>(k)] = static_cast<Scalar>(qp.hessian.data()[k]);
    mv[static_cast<size_t>(k)] = static_cast<Scalar>(m.data()[k]);
  }
  for (int k = 0; k < kRows * 60; ++k) {
    g[static_cast<size_t>(k)] = static_cast<Scalar>(g_double.data()[k]);
    mg[static_cast<size_t>(k)] = static_cast<Scalar>(mg_double.data()[k]);
  }
  for (int i = 0; i < kRows; ++i) {  // rows through the middle of the box, ±5 wide: they bind
    row_lower[static_cast<size_t>(i)] = Scalar(-5);
    row_upper[static_cast<size_t>(i)] = Scalar(5);
  }
  for (int i = 0; i < 60; ++i) {
    f[static_cast<size_t>(i)] = static_cast<Scalar>(qp.linear(i));
    lb[static_cast<size_t>(i)] = static_cast<Scalar>(qp.lower(i));
    ub[static_cast<size_t>(i)] = static_cast<Scalar>(qp.upper(i));
  }
  auto workspace = std::make_unique<RowsQpWorkspace<Scalar, 60, kRows>>();
  const double mu = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(qp.hessian, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
  const RowsQpData<Scalar, 60, kRows> data{h.data(), mv.data(), g.data(), mg.data(), gram.data(), static_cast<Scalar>(0.99 * mu)};
  const RowsQpSettings<Scalar> settings;
  const long before = g_allocations.load();
  const RowsQpInfo info = SolveRowsQp<Scalar, 60, kRows>(data, f.data(), lb.data(), ub.data(), row_lower.data(), row_upper.data(),
                                                         settings, *workspace, u.data());
  CHECK(g_allocations.load() == before);
  CHECK(info.status != SolveStatus::kInvalidInput);
  CHECK(info.iterations > 10);
}

TEST_CASE("SolveRowsQp: no heap allocation, double and float") {
  const auto all = qp_data::LoadAllQpInstances(std::string(HOLDFAST_TEST_DATA_DIR) + "/qp");
  for (const auto& qp : all) {
    if (qp.name != "stress_t00.00") continue;
    CheckRowsNoAllocation<double>(qp);
    CheckRowsNoAllocation<float>(qp);
  }
}

}  // namespace
}  // namespace holdfast::runtime
