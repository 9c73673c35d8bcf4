#pragma once
// The seeded random driver of the step fuzz cases, shared by the every-run test cases
// (step_fuzz_test.cpp) and the long run (step_fuzz_long_test.cpp): the case generator, the
// campaign over a box-only controller (Campaign) and over a constrained one (RowsCampaign), with
// the path statistics each prints and the minimum shares each asserts.
//
// Box-only controllers: every generated controller, float included, with its own data and with a
// copy whose iteration caps are starved (so the capped path is fuzzed too). Each controller's run
// prints the share of cases on each step path and asserts a minimum for each: a fuzz that never
// reaches a path tests nothing there.
//
// The constrained controllers (kNumRows > 0: rows on predicted states and inputs, soft and hard)
// have a generator of their own (CaseGenerator::NextConstrained): two fifths of the cases from the
// box-only controllers' generator, the rest from regimes that make the rows bind: states at a
// constraint's bound (θ at ±0.05 rad, z at −0.05 m, φ ± θ at ±0.75°; on it, just inside, just
// outside, with the rate towards it), large previewed wrenches (0.1–500 N, N m: constant, ramps,
// steps), states far from station (positions to 10³ m, any angle), and special values (NaN, ±Inf,
// 1e300, > 10⁶) among them. Their starved copy also caps the rows solver at one iteration. Each
// prints its path × status histogram.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "controllers.hpp"
#include "step_fuzz.hpp"

namespace holdfast::fuzz {

/// Byte buffers biased towards cases the solver must really work on. Per case a regime: every
/// entry near station (the unconstrained path), in the operating regime (constrained), or
/// huge-but-valid; sometimes one special value among them; sometimes fully random bytes. The
/// last two entries are the warm start and the previous thrust, mostly honest.
class CaseGenerator {
 public:
  explicit CaseGenerator(std::uint32_t seed) : rng_(seed) {}
  const std::vector<std::uint8_t>& Next(int entries) {
    bytes_.clear();
    Legacy(entries);
    return bytes_;
  }

  /// What the constrained regimes need to know of a controller: its sizes, operating point (state
  /// and reference entries are read relative to it), each state's kind, and its state rows.
  struct Layout {
    struct Row {
      int count;             ///< states in the combination (1 or 2)
      int state[2];          ///< their indices
      double coefficient[2];
      int rate[2];           ///< the rate states that move them
      double bound[2];       ///< the finite bounds of the combination
      int num_bounds;
    };
    int states, previewed, horizon;
    std::vector<double> operating_state;
    std::vector<int> kind;   ///< per state: 0 velocity, 1 position, 2 angle
    std::vector<Row> rows;
  };

  /// A case for a constrained controller (see the file comment).
  const std::vector<std::uint8_t>& NextConstrained(int entries, const Layout& layout) {
    bytes_.clear();
    const int regime = static_cast<int>(rng_() % 100);
    if (regime < 40) {
      Legacy(entries);
      return bytes_;
    }
    const int nx = layout.states, np = layout.previewed, n = layout.horizon;
    items_.assign(static_cast<std::size_t>(entries + 2), Item{});
    // The base: near station, some entries in the small operating regime (±0.1).
    for (int e = 0; e < entries; ++e) {
      const bool is_state = e < nx, is_reference = e >= nx && e < 2 * nx;
      const unsigned operating = is_state ? 30 : is_reference ? 15 : 40;
      items_[static_cast<std::size_t>(e)] = Selector(rng_() % 100 < operating ? (is_state || is_reference ? 0x17 : 7) : 9);
    }
    for (int e = entries; e < entries + 2; ++e) {  // memory: mostly honest
      items_[static_cast<std::size_t>(e)] = Selector(rng_() % 8 == 0 ? static_cast<int>(rng_() % 7) : 9);
    }
    const auto state = [&](int i, double absolute) { items_[static_cast<std::size_t>(i)] = Raw(absolute - layout.operating_state[static_cast<std::size_t>(i)]); };
    const auto reference = [&](int i, double absolute) {
      items_[static_cast<std::size_t>(nx + i)] = Raw(absolute - layout.operating_state[static_cast<std::size_t>(i)]);
    };
    bool special = false;
    if (regime < 70 || regime >= 95) {  // at a constraint's bound
      NearBounds(layout, state, reference);
      if (rng_() % 3 == 0) LargePreview(2 * nx, np, n, 30.0);
      special = regime >= 95;
    } else if (regime < 85) {  // large previewed wrenches
      if (rng_() % 2 == 0) NearBounds(layout, state, reference);
      LargePreview(2 * nx, np, n, 500.0);
    } else {  // far from station
      for (int i = 0; i < nx; ++i) {
        if (rng_() % 2 == 0) continue;
        const int kind = layout.kind[static_cast<std::size_t>(i)];
        const double value = kind == 1 ? Signed() * std::pow(10.0, Uniform(-1.0, 3.0))
                           : kind == 2 ? Signed() * Uniform(0.0, 3.14159265358979)
                                       : Signed() * Uniform(0.0, 3.0);
        if (rng_() % 4 == 0) {
          reference(i, value);
        } else {
          state(i, value);
        }
      }
      if (rng_() % 3 == 0) LargePreview(2 * nx, np, n, 100.0);
    }
    if (special || rng_() % 12 == 0) {  // one special value somewhere
      const auto at = static_cast<std::size_t>(rng_() % static_cast<unsigned>(entries + 2));
      items_[at] = rng_() % 5 == 0 ? Raw(Signed() * (1e6 + std::pow(10.0, Uniform(-3.0, 7.0)))) : Selector(static_cast<int>(rng_() % 7));
    }
    for (const Item& item : items_) Encode(item);
    return bytes_;
  }

 private:
  /// One entry of the byte stream: a ByteReader selector, or a raw double (selector 10).
  struct Item {
    bool raw = false;
    int selector = 9;
    double value = 0.0;
  };
  static Item Selector(int selector) { return Item{false, selector, 0.0}; }
  static Item Raw(double value) { return Item{true, 10, value}; }
  double Uniform(double low, double high) { return low + (high - low) * (static_cast<double>(rng_()) / 4294967296.0); }
  double Signed() { return rng_() % 2 == 0 ? 1.0 : -1.0; }
  void Encode(const Item& item) {
    if (item.raw) {
      std::uint64_t bits;
      std::memcpy(&bits, &item.value, sizeof bits);
      bytes_.push_back(static_cast<std::uint8_t>(10 | (rng_() & 0xF0)));  // selector % 16 == 10: 8 raw bytes follow
      for (int k = 0; k < 8; ++k) bytes_.push_back(static_cast<std::uint8_t>(bits >> (8 * k)));
      return;
    }
    // The low nibble picks the kind; 0x10 (random unless given) the sign or scale.
    const int selector = item.selector > 0x0F ? item.selector : (item.selector | static_cast<int>(rng_() & 0x10));
    bytes_.push_back(static_cast<std::uint8_t>(selector));
    bytes_.push_back(static_cast<std::uint8_t>(rng_()));
  }
  /// A state row at one of its bounds: on it, just inside or outside (10⁻⁹ … 5·10⁻² of the row's
  /// units), the combination split between its states; often with the rates towards or away from
  /// it, sometimes a second row, sometimes the reference beyond a bound.
  template <typename SetState, typename SetReference>
  void NearBounds(const Layout& layout, const SetState& state, const SetReference& reference) {
    if (layout.rows.empty()) return;
    const int rows = rng_() % 4 == 0 ? 2 : 1;
    for (int k = 0; k < rows; ++k) {
      const Layout::Row& row = layout.rows[rng_() % layout.rows.size()];
      static constexpr double kOffsets[] = {0.0, 1e-9, 1e-6, 1e-4, 1e-3, 1e-2, 5e-2};
      const double offset = Signed() * kOffsets[rng_() % 7] * Uniform(0.0, 1.0);
      const double value = row.bound[rng_() % static_cast<unsigned>(row.num_bounds)] + offset;
      const double split = row.count == 1 ? 1.0 : Uniform(-0.5, 1.5);
      const bool on_reference = rng_() % 5 == 0;
      for (int j = 0; j < row.count; ++j) {
        const double part = (j == 0 ? split : 1.0 - split) * value / row.coefficient[j];
        if (on_reference) {
          reference(row.state[j], part);
        } else {
          state(row.state[j], part);
        }
        if (rng_() % 5 < 3) state(row.rate[j], Signed() * Uniform(0.0, 0.2));
      }
    }
  }
  /// Previewed wrenches up to `largest` (N, N m): per channel nothing, a constant, a ramp, a step
  /// or noise; sometimes one huge-but-valid entry.
  void LargePreview(int first, int np, int n, double largest) {
    for (int c = 0; c < np; ++c) {
      const int shape = static_cast<int>(rng_() % 5);
      if (shape == 0) continue;
      const double amplitude = Signed() * largest * std::pow(10.0, Uniform(-3.0, 0.0));
      const int step_at = static_cast<int>(rng_() % static_cast<unsigned>(n));
      for (int j = 0; j < n; ++j) {
        const double value = shape == 1 ? amplitude
                           : shape == 2 ? amplitude * (j + 1) / n
                           : shape == 3 ? (j >= step_at ? amplitude : 0.0)
                                        : amplitude * Uniform(-1.0, 1.0);
        items_[static_cast<std::size_t>(first + j * np + c)] = Raw(value);  // PreviewMatrix is column-major
      }
    }
    if (rng_() % 10 == 0) items_[static_cast<std::size_t>(first + static_cast<int>(rng_() % static_cast<unsigned>(np * n)))] = Selector(4 + static_cast<int>(rng_() % 2));
  }

  /// The box-only controllers' cases (unchanged, so their seeded runs are too).
  void Legacy(int entries) {
    const int regime = static_cast<int>(rng_() % 100);
    const int special_at = regime < 80 ? -1 : static_cast<int>(rng_() % static_cast<unsigned>(entries + 2));
    for (int e = 0; e < entries + 2; ++e) {
      if (regime >= 95) {
        for (int k = 0; k < 9; ++k) bytes_.push_back(static_cast<std::uint8_t>(rng_()));
        continue;
      }
      std::uint8_t selector;
      if (e == special_at) {
        selector = static_cast<std::uint8_t>(rng_() % 7);              // NaN, Inf, 1e300, denormal, huge, edges
      } else if (e >= entries) {
        selector = static_cast<std::uint8_t>(rng_() % 8 == 0 ? rng_() % 7 : 9);  // memory: mostly honest
      } else if (regime < 30) {
        selector = 9;                                                 // near station
      } else if (regime < 36) {
        selector = static_cast<std::uint8_t>(4 + rng_() % 2);         // huge but valid
      } else {
        selector = static_cast<std::uint8_t>(7 + rng_() % 2);         // operating regime
      }
      selector = static_cast<std::uint8_t>(selector | (rng_() & 0x10));
      bytes_.push_back(selector);
      bytes_.push_back(static_cast<std::uint8_t>(rng_()));
      if (selector % 16 >= 10) {
        for (int k = 0; k < 7; ++k) bytes_.push_back(static_cast<std::uint8_t>(rng_()));
      }
    }
  }

  std::mt19937 rng_;
  std::vector<std::uint8_t> bytes_;
  std::vector<Item> items_;
};

// Case counts are scaled by HOLDFAST_FUZZ_CASES_PERCENT (tests/fuzz/CMakeLists.txt): the
// sanitizer build (scripts/test, stage 1) runs a tenth of them, instrumented code being about 10×
// slower there, and the full count runs uninstrumented in stage 2.
#ifndef HOLDFAST_FUZZ_CASES_PERCENT
#define HOLDFAST_FUZZ_CASES_PERCENT 100
#endif
inline constexpr long Scaled(long cases) { return cases * HOLDFAST_FUZZ_CASES_PERCENT / 100; }

/// Minimum shares of the cases (of the variant with the generated caps) on each path, and of
/// capped steps with starved caps. Chosen at about half the shares measured with these seeds
/// (printed by every run), so that a generator change that stops reaching a path fails.
struct PathShares {
  double unconstrained, minimiser, linear_term, invalid, capped_when_starved;
};

template <typename Controller>
void Campaign(const char* name, std::uint32_t seed, long cases, const PathShares& minimum) {
  using Problem = typename Controller::Problem;
  const int entries = 2 * Problem::kNumStates + Problem::kNumPreviewed * Problem::kHorizon;
  Problem starved = Controller::problem();
  Starve(starved);
  auto workspace = std::make_unique<typename Controller::Workspace>();
  runtime::MpcReset(*workspace);
  CaseGenerator generator(seed);
  long failures = 0;
  std::array<long, 4> paths{};  // by StepPath
  std::array<long, 4> statuses{};  // by SolveStatus
  long normal_cases = 0, starved_cases = 0, starved_capped = 0, solver_rejected = 0;
  for (long k = 0; k < cases; ++k) {
    const auto& bytes = generator.Next(entries);
    const bool starve = k % 4 == 3;
    const CaseOutcome outcome = CheckStep(starve ? starved : Controller::problem(), bytes.data(), bytes.size(), *workspace);
    if (!outcome.ok && ++failures <= 5) FAIL_CHECK(std::string(name) << ": contract broken at case " << k);
    solver_rejected += outcome.solver_rejected ? 1 : 0;
    if (starve) {
      ++starved_cases;
      starved_capped += outcome.status == runtime::SolveStatus::kMaxIterations ? 1 : 0;
    } else {
      ++normal_cases;
      ++paths[static_cast<std::size_t>(outcome.path)];
      ++statuses[static_cast<std::size_t>(outcome.status)];
    }
    if (k % 1000 == 999) runtime::MpcReset(*workspace);
  }
  const auto share = [&](long n, long of) { return of > 0 ? static_cast<double>(n) / static_cast<double>(of) : 0.0; };
  const double unconstrained = share(paths[static_cast<std::size_t>(runtime::StepPath::kUnconstrained)], normal_cases);
  const double minimiser = share(paths[static_cast<std::size_t>(runtime::StepPath::kMinimiser)], normal_cases);
  const double linear_term = share(paths[static_cast<std::size_t>(runtime::StepPath::kLinearTerm)], normal_cases);
  const double invalid = share(paths[static_cast<std::size_t>(runtime::StepPath::kInvalidInput)], normal_cases);
  const double capped = share(starved_capped, starved_cases);
  std::printf("fuzz %-28s %7ld cases: paths unconstrained %.3f, minimiser %.3f, linear term %.3f, invalid %.3f; "
              "status converged %.3f, max_iterations %.4f, solved_inaccurate %.4f; starved caps: max_iterations %.3f; "
              "f beyond the solver's limit %ld\n",
              name, cases, unconstrained, minimiser, linear_term, invalid,
              share(statuses[static_cast<std::size_t>(runtime::SolveStatus::kConverged)], normal_cases),
              share(statuses[static_cast<std::size_t>(runtime::SolveStatus::kMaxIterations)], normal_cases),
              share(statuses[static_cast<std::size_t>(runtime::SolveStatus::kSolvedInaccurate)], normal_cases), capped,
              solver_rejected);
  CHECK(failures == 0);
  CHECK(unconstrained >= minimum.unconstrained);
  CHECK(minimiser >= minimum.minimiser);
  CHECK(linear_term >= minimum.linear_term);
  CHECK(invalid >= minimum.invalid);
  CHECK(capped >= minimum.capped_when_starved);
}

// Double controllers: every path. Float controllers never take the minimiser path (its a-priori
// term is not rigorous in float), so their minimum there is 0.
// Measured at 2026-12-17 (smallest over the double controllers): unconstrained 0.081, minimiser
// 0.083, linear term 0.050, invalid 0.229, capped when starved 0.451; float: 0.301, –, 0.470,
// 0.229, 0.466.
inline constexpr PathShares kDouble{0.04, 0.04, 0.025, 0.1, 0.2};
inline constexpr PathShares kFloat{0.15, 0.0, 0.2, 0.1, 0.2};
// The 4 s move-blocked BlueROV2 horizon (bluerov2_heavy_long, cond(H) 1.8e8): the minimiser's
// a-priori error term never falls below the tolerance nor the linear term's, so it takes the
// linear-term path instead (measured 2026-12-25: unconstrained 0.303, minimiser 0, linear term
// 0.456, invalid 0.240, capped when starved 0.444).
inline constexpr PathShares kLongBlocked{0.15, 0.0, 0.2, 0.1, 0.2};

// ---- Constrained controllers ----

/// A state row of a constrained controller's spec, by state names: Σ coefficient·state within the
/// bounds (specs/*.toml [[constraints]]); the rates are the states that move each one.
struct StateRowByName {
  std::vector<const char*> states;
  std::vector<double> coefficients;
  std::vector<const char*> rates;
  std::vector<double> bounds;
};

template <typename Controller>
int StateIndex(const char* name) {
  for (int i = 0; i < Controller::kNumStates; ++i) {
    if (std::strcmp(Controller::kStateNames[i], name) == 0) return i;
  }
  FAIL("no state " << name << " in " << Controller::kName);
  return 0;
}

template <typename Controller>
CaseGenerator::Layout MakeLayout(const std::vector<StateRowByName>& rows) {
  using Problem = typename Controller::Problem;
  CaseGenerator::Layout layout;
  layout.states = Problem::kNumStates;
  layout.previewed = Problem::kNumPreviewed;
  layout.horizon = Problem::kHorizon;
  for (int i = 0; i < Problem::kNumStates; ++i) {
    layout.operating_state.push_back(static_cast<double>(Controller::problem().operating_state[i]));
    const std::string name = Controller::kStateNames[i];
    layout.kind.push_back(name == "x" || name == "y" || name == "z" ? 1 : name == "phi" || name == "theta" || name == "psi" ? 2 : 0);
  }
  for (const StateRowByName& by_name : rows) {
    CaseGenerator::Layout::Row row{};
    row.count = static_cast<int>(by_name.states.size());
    REQUIRE((row.count >= 1 && row.count <= 2 && by_name.coefficients.size() == by_name.states.size() &&
             by_name.rates.size() == by_name.states.size() && !by_name.bounds.empty() && by_name.bounds.size() <= 2));
    for (int j = 0; j < row.count; ++j) {
      row.state[j] = StateIndex<Controller>(by_name.states[static_cast<std::size_t>(j)]);
      row.coefficient[j] = by_name.coefficients[static_cast<std::size_t>(j)];
      row.rate[j] = StateIndex<Controller>(by_name.rates[static_cast<std::size_t>(j)]);
    }
    row.num_bounds = static_cast<int>(by_name.bounds.size());
    for (int b = 0; b < row.num_bounds; ++b) row.bound[b] = by_name.bounds[static_cast<std::size_t>(b)];
    layout.rows.push_back(row);
  }
  return layout;
}

/// Minimum shares (of the cases with the generated caps) on each path of a constrained step, and
/// of capped steps with starved caps; about half the shares measured with these seeds. Since the
/// rows solves share one budget per step (derived Nu·N + Nc), 15–33 % of the cases with the
/// generated caps (these far-off states) take the box-only solve (rows_fallback), and a soft row
/// gives way on 4–8 % of all cases (measured with these seeds).
struct RowsPathShares {
  double unconstrained, rows, fallback, relaxed, invalid, capped_when_starved;
  double slack;  ///< cases where a soft row gave way (StepInfo::largest_slack > 0)
};

inline constexpr int kNumPaths = 7;     // StepPath values
inline constexpr int kNumStatuses = 5;  // SolveStatus values

/// `cases` seeded cases on a constrained controller (a quarter of them with starved caps), one
/// workspace reset every 1000 cases, so a failing case k reproduces by rerunning the seed's cases
/// from k − k mod 1000 (CheckStep prints its inputs; CheckSignals reruns them on a workspace).
/// Prints the path shares, the rows checks' figures, the path × status histogram; asserts no
/// broken contract and the minimum shares.
template <typename Controller>
void RowsCampaign(const char* name, std::uint32_t seed, long cases, const RowsPathShares& minimum,
                  const std::vector<StateRowByName>& state_rows) {
  using Problem = typename Controller::Problem;
  static_assert(Problem::kNumRows > 0, "RowsCampaign: a constrained controller");
  const int entries = 2 * Problem::kNumStates + Problem::kNumPreviewed * Problem::kHorizon;
  const CaseGenerator::Layout layout = MakeLayout<Controller>(state_rows);
  Problem starved = Controller::problem();
  Starve(starved);
  auto workspace = std::make_unique<typename Controller::Workspace>();
  runtime::MpcReset(*workspace);
  CaseGenerator generator(seed);
  long failures = 0;
  std::array<std::array<std::array<long, kNumStatuses>, kNumPaths>, 2> histogram{};  // [starved][path][status]
  std::array<long, 2> counts{};
  long rows_checked = 0, gave_way = 0, inaccurate = 0, rows_converged = 0, certificate_above = 0;
  long infeasible_proved = 0, infeasible_unreported = 0;
  std::string unreported_cases;  // the first few, "case (path/status)"
  double worst_ratio = 0.0, worst_inaccurate = 0.0, largest_slack = 0.0, worst_certificate = 0.0;
  const auto start = std::chrono::steady_clock::now();
  for (long k = 0; k < cases; ++k) {
    const auto& bytes = generator.NextConstrained(entries, layout);
    const bool starve = k % 4 == 3;
    const CaseOutcome outcome = CheckStep(starve ? starved : Controller::problem(), bytes.data(), bytes.size(), *workspace);
    if (!outcome.ok && ++failures <= 5) {
      FAIL_CHECK(std::string(name) << ": contract broken at case " << k << std::string(starve ? " (starved caps)" : "") << ", seed " << seed);
    }
    const auto s = static_cast<std::size_t>(starve ? 1 : 0);
    ++counts[s];
    ++histogram[s][static_cast<std::size_t>(outcome.path)][static_cast<std::size_t>(outcome.status)];
    if (outcome.rows_checked) {
      ++rows_checked;
      worst_ratio = std::max(worst_ratio, outcome.row_ratio);
    }
    if (outcome.largest_slack > 0.0) {
      ++gave_way;
      largest_slack = std::max(largest_slack, outcome.largest_slack);
    }
    if (outcome.path == runtime::StepPath::kRows && outcome.status == runtime::SolveStatus::kConverged) {
      ++rows_converged;
      const double ratio = outcome.optimality / static_cast<double>(Controller::problem().tolerance);
      if (!(ratio <= 1.0)) ++certificate_above;
      if (!(ratio <= worst_certificate)) worst_certificate = ratio;
    }
    if (outcome.path == runtime::StepPath::kRows && outcome.status == runtime::SolveStatus::kSolvedInaccurate) {
      ++inaccurate;
      worst_inaccurate = std::max(worst_inaccurate, outcome.inaccurate_row_ratio);
    }
    infeasible_proved += outcome.infeasible_proved ? 1 : 0;
    if (outcome.infeasible_unreported && ++infeasible_unreported <= 3) {
      unreported_cases += std::string(unreported_cases.empty() ? "" : ", ") + std::to_string(k) + (starve ? " starved" : "") + " (" +
                          runtime::ToString(outcome.path) + "/" + runtime::ToString(outcome.status) + ")";
    }
    if (k % 1000 == 999) runtime::MpcReset(*workspace);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const auto share = [&](long n, long of) { return of > 0 ? static_cast<double>(n) / static_cast<double>(of) : 0.0; };
  const auto on_path = [&](std::size_t s, runtime::StepPath path) {
    long n = 0;
    for (long v : histogram[s][static_cast<std::size_t>(path)]) n += v;
    return n;
  };
  const auto with_status = [&](std::size_t s, runtime::SolveStatus status) {
    long n = 0;
    for (const auto& by_status : histogram[s]) n += by_status[static_cast<std::size_t>(status)];
    return n;
  };
  using runtime::SolveStatus;
  using runtime::StepPath;
  const double unconstrained = share(on_path(0, StepPath::kUnconstrained), counts[0]);
  const double rows = share(on_path(0, StepPath::kRows), counts[0]);
  const double fallback = share(on_path(0, StepPath::kRowsFallback), counts[0]);
  const double relaxed = share(on_path(0, StepPath::kRowsRelaxed), counts[0]);
  const double invalid = share(on_path(0, StepPath::kInvalidInput), counts[0]);
  const double capped = share(with_status(1, SolveStatus::kMaxIterations), counts[1]);
  std::printf("fuzz %-28s %7ld cases in %.1f s: paths unconstrained %.3f, rows %.3f, rows_fallback %.4f, rows_relaxed %.4f, "
              "invalid %.3f; status converged %.3f, max_iterations %.4f, solved_inaccurate %.4f, infeasible %.4f; "
              "starved caps: max_iterations %.3f, rows_fallback %.3f\n",
              name, cases, seconds, unconstrained, rows, fallback, relaxed, invalid,
              share(with_status(0, SolveStatus::kConverged), counts[0]), share(with_status(0, SolveStatus::kMaxIterations), counts[0]),
              share(with_status(0, SolveStatus::kSolvedInaccurate), counts[0]), share(with_status(0, SolveStatus::kInfeasible), counts[0]),
              capped, share(on_path(1, StepPath::kRowsFallback), counts[1]));
  std::printf("fuzz %-28s rows checked on %ld cases (worst violation %.3g of the tolerance), a soft row gave way on %ld "
              "(largest slack %.3g), rows + solved_inaccurate on %ld (worst violation %.3g of the tolerance, not checked)\n",
              name, rows_checked, worst_ratio, gave_way, largest_slack, inaccurate, worst_inaccurate);
  std::printf("fuzz %-28s rows + converged on %ld cases: the rows solver's certificate above the tolerance on %ld "
              "(largest %.3g x the tolerance; an estimate, docs/solver.md 9b)\n",
              name, rows_converged, certificate_above, worst_certificate);
  std::printf("fuzz %-28s hard rows provably infeasible on %ld cases; of them with a status other than infeasible or "
              "max_iterations: %ld%s%s%s\n",
              name, infeasible_proved, infeasible_unreported, unreported_cases.empty() ? "" : " (first: cases ", unreported_cases.c_str(),
              unreported_cases.empty() ? "" : ")");
  for (std::size_t s = 0; s < 2; ++s) {
    std::string line;
    for (std::size_t path = 0; path < kNumPaths; ++path) {
      for (std::size_t status = 0; status < kNumStatuses; ++status) {
        const long n = histogram[s][path][status];
        if (n == 0) continue;
        line += std::string(line.empty() ? "" : ", ") + runtime::ToString(static_cast<StepPath>(path)) + "/" +
                runtime::ToString(static_cast<SolveStatus>(status)) + " " + std::to_string(n);
      }
    }
    std::printf("fuzz %-28s %s (%ld): %s\n", name, s == 0 ? "generated caps" : "starved caps  ", counts[s], line.c_str());
  }
  CHECK(failures == 0);
  // Infeasible hard rows the step reports as solved (a finding of these campaigns, fixed: the
  // step now takes a rows solve that ends solved-inaccurate with a violation beyond √tolerance of
  // the box as infeasible; its reproducer is in step_fuzz_test.cpp).
  CHECK_MESSAGE(infeasible_unreported == 0, std::string(name) << ": " << infeasible_unreported
                                                 << " cases with provably infeasible hard rows and a status other than infeasible");
  CHECK(unconstrained >= minimum.unconstrained);
  CHECK(rows >= minimum.rows);
  CHECK(fallback >= minimum.fallback);
  CHECK(relaxed >= minimum.relaxed);
  CHECK(invalid >= minimum.invalid);
  CHECK(capped >= minimum.capped_when_starved);
  CHECK(share(gave_way, cases) >= minimum.slack);
}

// Measured at 9d1fb4f, 2026-12-24 (seeds 60–63 of the long run, 1.5–3·10⁵ cases each; the
// every-run seeds 50–53 within 0.01): unconstrained 0.12–0.16, rows 0.42 (depth ceiling) – 0.69,
// rows_fallback 0–0.0007, rows_relaxed 0.25 (depth ceiling; 0 for the others: the pitch envelope
// has no hard rows, the arm's hard rows are on inputs and always within reach), invalid
// 0.19–0.20, capped when starved 0.63–0.69, a soft row giving way 0.22–0.28 (0 with hard rows
// only). The minimums are about half.
inline constexpr RowsPathShares kSoftRowsMinimum{0.06, 0.3, 0.0, 0.0, 0.1, 0.3, 0.02};
inline constexpr RowsPathShares kHardRowsMinimum{0.06, 0.2, 0.0, 0.1, 0.1, 0.3, 0.0};

// The state rows of specs/koch2017_pitch_envelope.toml, koch2017_depth_ceiling.toml and
// bluerov2_heavy_arm_envelope.toml (the arm's vertical_group is a row on inputs: large heave
// previews make it bind).
inline const std::vector<StateRowByName> kPitchEnvelope{{{"theta"}, {1.0}, {"q"}, {-0.05, 0.05}}};
inline const std::vector<StateRowByName> kDepthCeiling{{{"z"}, {1.0}, {"w"}, {-0.05}}};
inline const std::vector<StateRowByName> kArmEnvelope{{{"phi", "theta"}, {1.0, 1.0}, {"p", "q"}, {-0.01309, 0.01309}},
                                                      {{"phi", "theta"}, {1.0, -1.0}, {"p", "q"}, {-0.01309, 0.01309}}};

}  // namespace holdfast::fuzz
