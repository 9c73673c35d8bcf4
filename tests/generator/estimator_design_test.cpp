// The [estimator] design (estimator_design.cpp): the filter's model is the controller's own
// discrete model, Q is W diag(σ_w²) Wᵀ + diag(σ_x²) of the spec's values, P₀ = diag(σ₀²); the
// emitted arrays parse back to those doubles; the reported steady-state std is that of the
// filter's Riccati fixed point, below the reading noise it assumes.
#include <doctest/doctest.h>

#include <cstdlib>
#include <string>

#include "holdfast/gen/emit.hpp"
#include "holdfast/gen/generate.hpp"
#include "holdfast/gen/spec.hpp"

namespace holdfast::gen {
namespace {

const char* kSpec = R"(
[controller]
name = "estimated"
[model]
name = "koch2017"
[horizon]
sample_time = 0.2
steps = 10
[weights]
state = [0, 0, 0, 0, 0, 0, 5, 5, 10, 1, 40, 1]
input = 5e-7
[inputs]
lower = -50.0
upper = 50.0
[preview]
channels = ["w1", "w5"]
[estimator]
wrench_noise = { w1 = 2.0, w5 = 0.5 }
state_noise = 1e-3
initial_std = { x = 0.3 }
max_delay = 7
gate = 5.0
)";

/// The first number after "name[] = {" in the emitted source.
double FirstValue(const std::string& source, const std::string& name) {
  const size_t at = source.find("constexpr Scalar " + name + "[] = {");
  REQUIRE(at != std::string::npos);
  const size_t start = source.find_first_of("-0123456789", source.find('{', at));
  return std::strtod(source.c_str() + start, nullptr);
}

TEST_CASE("Estimator design: the controller's discrete model, Q and P0 from the spec, emitted exactly") {
  const GeneratedController g = Generate(ParseSpecText(kSpec, "estimated.toml"));
  REQUIRE(g.estimator.has_value());
  const EstimatorDesign& e = *g.estimator;
  CHECK(e.state == g.discrete.state);
  CHECK(e.input == g.discrete.input);
  REQUIRE(e.preview.cols() == 2);
  CHECK(e.preview.col(0) == g.discrete.disturbance.col(0));
  CHECK(e.preview.col(1) == g.discrete.disturbance.col(4));
  CHECK(e.affine == g.discrete.affine);
  // A table names some signals, the others keep the default (wrench 1.0, initial std 1.0).
  Eigen::VectorXd sw = Eigen::VectorXd::Ones(6);
  sw(0) = 2.0;
  sw(4) = 0.5;
  Eigen::MatrixXd q = g.discrete.disturbance * sw.array().square().matrix().asDiagonal() * g.discrete.disturbance.transpose();
  q.diagonal().array() += 1e-6;
  CHECK((e.process_noise - q).cwiseAbs().maxCoeff() <= 1e-15 * q.cwiseAbs().maxCoeff());
  CHECK(e.process_noise == e.process_noise.transpose());
  CHECK(e.initial_variance(6) == doctest::Approx(0.09).epsilon(1e-15));
  CHECK(e.initial_variance(0) == 1.0);
  // Steady-state posterior std below the reading noise of each read state (2 cm, 0.5°).
  CHECK(e.reference_posterior_std(6) < 0.02);
  CHECK(e.reference_posterior_std(6) > 0.0);
  CHECK(e.reference_posterior_std(10) < 0.5 * 3.14159265358979 / 180.0);
  // Emitted so that the numbers parse back to the same doubles.
  const auto files = EmitController(g);
  const std::string& header = files[0].text;
  const std::string& source = files[1].text;
  CHECK(header.find("inline constexpr int kEstimatorMaxDelay = 7;") != std::string::npos);
  CHECK(header.find("static constexpr bool kHasEstimator = true;") != std::string::npos);
  CHECK(FirstValue(source, "kEstimatorState") == e.state(0, 0));
  CHECK(FirstValue(source, "kEstimatorProcessNoise") == e.process_noise(0, 0));
  CHECK(FirstValue(source, "kEstimatorInitialVariance") == e.initial_variance(0));
  CHECK(source.find("kEstimatorProcessNoise, kEstimatorInitialVariance, 5.0};") != std::string::npos);
}

TEST_CASE("Estimator design with [offset_free]: the state is [x, d], d a random walk entering through the observer's W_d") {
  const std::string spec = std::string(kSpec) + "[offset_free]\nchannels = [\"w1\", \"w3\"]\ndisturbance_noise = [0.5, 2.0]\n";
  const GeneratedController g = Generate(ParseSpecText(spec, "estimated.toml"));
  REQUIRE(g.estimator.has_value());
  REQUIRE(g.offset_free.has_value());
  const EstimatorDesign& e = *g.estimator;
  const int ns = 12, nd = 2;
  REQUIRE(e.state.rows() == ns + nd);
  CHECK(e.state.topLeftCorner(ns, ns) == g.discrete.state);
  CHECK(e.state.topRightCorner(ns, nd) == g.offset_free->disturbance_input);
  CHECK(e.state.bottomLeftCorner(nd, ns) == Eigen::MatrixXd::Zero(nd, ns));
  CHECK(e.state.bottomRightCorner(nd, nd) == Eigen::MatrixXd::Identity(nd, nd));
  CHECK(e.input.topRows(ns) == g.discrete.input);
  CHECK(e.input.bottomRows(nd) == Eigen::MatrixXd::Zero(nd, 6));
  CHECK(e.preview.bottomRows(nd) == Eigen::MatrixXd::Zero(nd, 2));
  CHECK(e.affine.tail(nd) == Eigen::VectorXd::Zero(nd));
  // Q: the vehicle block as without [offset_free], the disturbance block diag(disturbance_noise).
  const GeneratedController plain = Generate(ParseSpecText(kSpec, "estimated.toml"));
  CHECK(e.process_noise.topLeftCorner(ns, ns) == plain.estimator->process_noise);
  CHECK(e.process_noise.bottomRightCorner(nd, nd) == Eigen::Vector2d(0.5, 2.0).asDiagonal().toDenseMatrix());
  CHECK(e.process_noise.topRightCorner(ns, nd) == Eigen::MatrixXd::Zero(ns, nd));
  CHECK(e.initial_variance.tail(nd) == Eigen::Vector2d(50.0, 200.0));
  // The emitted header declares the augmented size and the combined step.
  const std::string header = EmitController(g)[0].text;
  CHECK(header.find("inline constexpr int kEstimatorStates = kNumStates + kNumEstimated;") != std::string::npos);
  CHECK(header.find("StepWithReadings(") != std::string::npos);
}

TEST_CASE("Estimator design: a controller without [estimator] emits nothing of it") {
  std::string text = kSpec;
  text = text.substr(0, text.find("[estimator]"));
  const GeneratedController g = Generate(ParseSpecText(text, "plain.toml"));
  CHECK(!g.estimator.has_value());
  const auto files = EmitController(g);
  CHECK(files[0].text.find("stimator") == std::string::npos);
  CHECK(files[1].text.find("stimator") == std::string::npos);
}

}  // namespace
}  // namespace holdfast::gen
