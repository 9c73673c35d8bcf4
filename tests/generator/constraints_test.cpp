// [[constraints]] → rows (generator/src/constraints.cpp): each row's value G U + o(z) is the
// constrained signal of the plan, checked against a forward simulation of the discrete model
// (not the condensed maps the rows are built from), plain and offset-free; the slacks' layout and
// prices; and the spec's errors, each naming the constraint, the field and the fix.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "holdfast/gen/generate.hpp"
#include "holdfast/gen/spec.hpp"

namespace holdfast::gen {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

const char* kBase = R"(
[controller]
name = "rows_ctl"
[model]
name = "koch2017"
[horizon]
sample_time = 0.2
steps = 8
[weights]
state = [0, 0, 0, 0, 0, 0, 5, 5, 10, 1, 40, 1]
input = 5e-7
[inputs]
lower = -50.0
upper = 50.0
[preview]
channels = ["w1", "w5"]
)";

const char* kConstraints = R"(
[[constraints]]
name = "mixed"
combination = { theta = 1.0, z = -0.5, F5 = 0.01, F2 = -0.02 }
lower = -0.2
upper = 0.3
steps = [1, 6]
soft = true
weight = 50.0

[[constraints]]
name = "ceiling"
signal = "z"
lower = -0.1
steps = [2, 8]

[[constraints]]
name = "thrust_sum"
combination = { F1 = 1.0, F2 = 1.0 }
upper = 30.0
)";

std::string Error(const std::string& text) {
  try {
    Generate(ParseSpecText(text, "bad.toml"));
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

/// Checks every row against the forward simulation x_{k+1} = A x_k + B δu_k + W_p w_k + e
/// (+ W_d d offset-free), on random deviations, inputs, previews and disturbance states.
void CheckRowsAgainstSimulation(const GeneratedController& g) {
  REQUIRE(g.constraints.has_value());
  const ConstraintRows& rows = *g.constraints;
  const int nx = g.qp.num_states, nu = g.qp.num_inputs, np = g.qp.num_previewed, N = g.qp.horizon;
  const int nd = g.offset_free ? static_cast<int>(g.offset_free->channels.size()) : 0;
  // U holds one input per move block (per step without blocking); the simulation applies block b's
  // input at each of its steps.
  const int nz = g.qp.num_decision_variables(), nq = 2 * nx + np * N + nd;
  std::mt19937 rng(17);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd dx0(nx), v(nz), u(nu * N), w(np * N), d(nd);
    for (int i = 0; i < nx; ++i) dx0(i) = 0.3 * normal(rng);
    for (int i = 0; i < nz; ++i) v(i) = 10.0 * normal(rng);
    for (int k = 0; k < N; ++k) u.segment(k * nu, nu) = v.segment(g.qp.BlockOf(k) * nu, nu);
    for (int i = 0; i < np * N; ++i) w(i) = 5.0 * normal(rng);
    for (int i = 0; i < nd; ++i) d(i) = 2.0 * normal(rng);
    Eigen::VectorXd z = Eigen::VectorXd::Zero(nq);
    z.head(nx) = dx0;
    z.segment(nx, nx) = Eigen::VectorXd::Constant(nx, 0.7);  // the reference does not enter the rows
    z.segment(2 * nx, np * N) = w;
    z.tail(nd) = d;
    std::vector<Eigen::VectorXd> x{dx0};
    for (int k = 0; k < N; ++k) {
      Eigen::VectorXd next = g.discrete.state * x.back() + g.discrete.input * u.segment(k * nu, nu) + g.discrete.affine;
      for (int c = 0; c < np; ++c) next += g.discrete.disturbance.col(g.spec.previewed_channels[static_cast<size_t>(c)]) * w(k * np + c);
      if (nd > 0) next += g.offset_free->disturbance_input * d;
      x.push_back(next);
    }
    int r = 0;
    for (const ConstraintSpec& c : g.spec.constraints) {
      for (int k = c.first_step; k <= c.last_step; ++k) {
        double signal = c.state_coefficients.dot(g.spec.operating_state + x[static_cast<size_t>(k)]);
        if (k < N) signal += c.input_coefficients.dot(g.trim.input + u.segment(k * nu, nu));
        const int sides = (std::isfinite(c.lower) ? 1 : 0) + (std::isfinite(c.upper) ? 1 : 0);
        for (int side = 0; side < sides; ++side, ++r) {
          CAPTURE(rows.row_names[static_cast<size_t>(r)]);
          const double value = rows.matrix.row(r).head(nz).dot(v) + rows.offset(r) + rows.parameter_map.row(r).dot(z);
          CHECK(value == doctest::Approx(signal).epsilon(1e-9).scale(1.0));
        }
      }
    }
    CHECK(r == rows.num_rows);
  }
}

}  // namespace

TEST_CASE("Constraints: rows are the plan's signals (forward simulation), for states, inputs and combinations") {
  const GeneratedController g = Generate(ParseSpecText(std::string(kBase) + kConstraints, "rows.toml"));
  CheckRowsAgainstSimulation(g);
  const ConstraintRows& rows = *g.constraints;
  // mixed: steps 1..6, two sides, soft: 12 rows, 6 slacks; ceiling: steps 2..8, one side: 7 rows;
  // thrust_sum: inputs only, steps 0..7 (u_0…u_{N−1}), one side: 8 rows. A slack per step, soft first.
  CHECK(rows.num_rows == 12 + 7 + 8);
  CHECK(rows.num_slacks == 6 + 7 + 8);
  CHECK(rows.num_soft_slacks == 6);
  CHECK(rows.row_names.front() == "mixed[k=1].lower");
  CHECK(rows.row_names[12] == "ceiling[k=2].lower");
  CHECK(rows.row_names.back() == "thrust_sum[k=7].upper");
  // The given weight is in the cost's units, the QP's price half of it; a hard row's 1000x the
  // soft rule's (10 x the multiplier of the row active alone).
  CHECK(rows.slack_price(0) == doctest::Approx(25.0));
  CHECK(rows.slack_price(6) > 1e3 * rows.slack_price(0) / 50.0);
  // Each soft row carries its slack with + on the lower side and − on the upper side.
  const int nz = g.qp.num_inputs * g.qp.horizon;
  CHECK(rows.matrix(0, nz + 0) == 1.0);
  CHECK(rows.matrix(1, nz + 0) == -1.0);
  CHECK(rows.lower(1) == -kInf);
  CHECK(rows.upper(0) == kInf);
}

TEST_CASE("Constraints: offset-free rows see the disturbance states") {
  const std::string spec = std::string(kBase) + "[offset_free]\nchannels = [\"w3\", \"w5\"]\n" + kConstraints;
  const GeneratedController g = Generate(ParseSpecText(spec, "rows_of.toml"));
  REQUIRE(g.offset_free.has_value());
  CheckRowsAgainstSimulation(g);
}

TEST_CASE("Constraints: with move blocking each row sees the input of the block that holds its step (plain and offset-free)") {
  // 8 steps in blocks [1, 3, 4]: a row at step k has block BlockOf(k)'s input, its states the held inputs.
  const std::string blocked = [] {
    std::string base(kBase);
    base.replace(base.find("steps = 8"), 9, "steps = 8\nblocks = [1, 3, 4]");
    return base;
  }();
  const GeneratedController g = Generate(ParseSpecText(blocked + kConstraints, "rows_blocked.toml"));
  REQUIRE(g.qp.num_decision_variables() == 3 * g.qp.num_inputs);
  CheckRowsAgainstSimulation(g);
  const GeneratedController of = Generate(ParseSpecText(blocked + "[offset_free]\nchannels = [\"w3\", \"w5\"]\n" + kConstraints,
                                                        "rows_blocked_of.toml"));
  CheckRowsAgainstSimulation(of);
}

TEST_CASE("Constraints: spec errors name the constraint, the field and the fix") {
  const std::string base(kBase);
  const auto with = [&](const std::string& body) { return base + "[[constraints]]\nname = \"c\"\n" + body; };
  std::string m = Error(with("signal = \"depth\"\nlower = 0.0\n"));
  CHECK(m.find("bad.toml: [constraints[0]].signal: \"depth\" is neither a state nor an input of model koch2017") != std::string::npos);
  CHECK(m.find("Fix: use a state (u v w p q r x y z phi theta psi) or an input (F1 F2 F3 F4 F5 F6)") != std::string::npos);
  m = Error(with("signal = \"z\"\ncombination = { z = 1.0 }\nlower = 0.0\n"));
  CHECK(m.find("[constraints[0] (\"c\")]: both signal and combination given") != std::string::npos);
  m = Error(with("signal = \"z\"\n"));
  CHECK(m.find("neither lower nor upper given") != std::string::npos);
  m = Error(with("signal = \"z\"\nlower = 1.0\nupper = 0.0\n"));
  CHECK(m.find("lower = 1 is above upper = 0") != std::string::npos);
  m = Error(with("signal = \"z\"\nlower = 0.0\nsteps = [0, 8]\n"));
  CHECK(m.find("[constraints[0]].steps: [0, 8] is not within [1, 8] in order (the row has states only") != std::string::npos);
  m = Error(with("signal = \"F1\"\nlower = 0.0\nsteps = [0, 8]\n"));
  CHECK(m.find("is not within [0, 7]") != std::string::npos);
  m = Error(with("signal = \"z\"\nlower = 0.0\nweight = 5.0\n"));
  CHECK(m.find("[constraints[0]].weight: only for soft constraints. Fix: add soft = true or remove the key") != std::string::npos);
  m = Error(with("signal = \"z\"\nlower = 0.0\nsoft = true\nweight = -1.0\n"));
  CHECK(m.find("[constraints[0]].weight: must be positive, got -1") != std::string::npos);
  m = Error(with("combination = { z = 0.0 }\nlower = 0.0\n"));
  CHECK(m.find("every coefficient is zero") != std::string::npos);
  m = Error(with("signal = \"z\"\nlower = 0.0\nbogus = 1\n"));
  CHECK(m.find("[constraints[0]].bogus: unknown key") != std::string::npos);
  // A row no input can move: the koch2017 vehicle's roll (no thruster makes a roll moment).
  m = Error(base + "[[constraints]]\nname = \"roll\"\nsignal = \"phi\"\nupper = 0.1\n");
  CHECK(m.find("BuildConstraintRows(): bad.toml: [[constraints]] \"roll\" at step 1 does not depend on the inputs") != std::string::npos);
  CHECK(m.find("Fix:") != std::string::npos);
  m = Error(std::string("[[constraints]]\nname = 1\n"));
  CHECK(!m.empty());
}

TEST_CASE("Constraints: the rows budget [solver].max_row_iterations, derived Nu·N + Nc or given, only with constraints") {
  const GeneratedController derived = Generate(ParseSpecText(std::string(kBase) + kConstraints, "rows.toml"));
  REQUIRE(derived.constraints.has_value());
  CHECK(derived.row_budget_derived);
  CHECK(derived.spec.max_row_iterations == 6 * 8 + derived.constraints->num_rows);
  const GeneratedController given =
      Generate(ParseSpecText(std::string(kBase) + "[solver]\nmax_row_iterations = 33\n" + kConstraints, "rows.toml"));
  CHECK(!given.row_budget_derived);
  CHECK(given.spec.max_row_iterations == 33);
  std::string m = Error(std::string(kBase) + "[solver]\nmax_row_iterations = 0\n" + kConstraints);
  CHECK(m.find("bad.toml: [solver].max_row_iterations: must be in [1, 100000], got 0") != std::string::npos);
  CHECK(m.find("Fix: use e.g. 80, or leave it out (derived: Nu·N + the number of rows)") != std::string::npos);
  m = Error(std::string(kBase) + "[solver]\nmax_row_iterations = 40\n");
  CHECK(m.find("[solver].max_row_iterations: only for a controller with [[constraints]]") != std::string::npos);
  CHECK(m.find("Fix: remove it, or add the [[constraints]] it is for") != std::string::npos);
}

}  // namespace holdfast::gen
