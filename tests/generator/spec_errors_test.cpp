// One test per malformed spec: each must fail with its own message that names the file, the
// field, the bad value and the fix, and leave no output behind.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "holdfast/gen/emit.hpp"
#include "holdfast/gen/generate.hpp"
#include "holdfast/gen/spec.hpp"
#include "holdfast/gen/write.hpp"

namespace holdfast::gen {
namespace {

const char* kValidSpec = R"(
[controller]
name = "test_ctl"
[model]
name = "koch2017"
[horizon]
sample_time = 0.2
steps = 10
[weights]
state = [0, 0, 0, 0, 0, 0, 5, 5, 10, 1, 40, 1]
input = 5e-7
terminal = "Q"
[inputs]
lower = -50.0
upper = 50.0
[preview]
channels = ["w1", "w5"]
)";

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  REQUIRE_MESSAGE(at != std::string::npos, from);
  return text.replace(at, from.size(), to);
}

// Runs the whole pipeline into a fresh folder, as holdfast-generate does; returns the error.
std::string GenerateError(const std::string& spec_text) {
  // One folder per test process: ctest runs the cases of this file in parallel.
  const auto out = std::filesystem::temp_directory_path() / ("holdfast_spec_errors_out_" + std::to_string(::getpid()));
  std::filesystem::remove_all(out);
  std::string message;
  try {
    const GeneratedController g = Generate(ParseSpecText(spec_text, "bad.toml"));
    WriteFilesAtomically(out.string(), EmitController(g));
  } catch (const std::exception& e) {
    message = e.what();
  }
  if (!message.empty()) CHECK_MESSAGE(!std::filesystem::exists(out), "partial output left behind");
  std::filesystem::remove_all(out);
  return message;
}

TEST_CASE("Spec: the valid base spec generates") { CHECK(GenerateError(kValidSpec).empty()); }

TEST_CASE("Spec error: a missing field names the field") {
  const std::string m = GenerateError(Replace(kValidSpec, "input = 5e-7\n", ""));
  CHECK(m.find("bad.toml: [weights].input: missing field") != std::string::npos);
  CHECK(m.find("Fix:") != std::string::npos);
}

TEST_CASE("Spec error: a weight of the wrong dimension says how many values are expected") {
  const std::string m = GenerateError(Replace(kValidSpec, "10, 1, 40, 1]", "10, 1, 40]"));
  CHECK(m.find("[weights].state: expected 12 numbers, one per state (u v w p q r x y z phi theta psi), got 11") != std::string::npos);
}

TEST_CASE("Spec error: a negative weight is rejected") {
  const std::string m = GenerateError(Replace(kValidSpec, "5, 5, 10", "5, -5, 10"));
  CHECK(m.find("[weights].state: diagonal entry 7 is negative (-5)") != std::string::npos);
}

TEST_CASE("Spec error: a non-finite weight is rejected") {
  const std::string m = GenerateError(Replace(kValidSpec, "40, 1]", "nan, 1]"));
  CHECK(m.find("[weights].state[10]: expected a finite number, got nan") != std::string::npos);
}

TEST_CASE("Spec error: an R that is not positive definite is rejected") {
  const std::string m = GenerateError(Replace(kValidSpec, "input = 5e-7", "input = [5e-7, 5e-7, 0, 5e-7, 5e-7, 5e-7]"));
  CHECK(m.find("[weights].input: the matrix is not positive definite (smallest eigenvalue 0)") != std::string::npos);
  CHECK(m.find("every input needs a positive weight") != std::string::npos);
}

TEST_CASE("Spec error: a horizon N <= 0 is rejected") {
  const std::string m = GenerateError(Replace(kValidSpec, "steps = 10", "steps = 0"));
  CHECK(m.find("[horizon].steps: must be positive, got 0") != std::string::npos);
}

TEST_CASE("Spec error: a sample time Ts <= 0 is rejected") {
  const std::string m = GenerateError(Replace(kValidSpec, "sample_time = 0.2", "sample_time = -0.2"));
  CHECK(m.find("[horizon].sample_time: must be positive, got -0.2") != std::string::npos);
}

TEST_CASE("Spec error: an unknown model lists the known ones") {
  const std::string m = GenerateError(Replace(kValidSpec, "name = \"koch2017\"", "name = \"nessie\""));
  CHECK(m.find("[model].name: unknown model \"nessie\"") != std::string::npos);
  CHECK(m.find("koch2017") != std::string::npos);
}

TEST_CASE("Spec error: a lower bound above the upper bound is rejected") {
  const std::string m = GenerateError(Replace(kValidSpec, "lower = -50.0", "lower = [-50, -50, 60, -50, -50, -50]"));
  CHECK(m.find("lower bound 60 of F3 is above its upper bound 50") != std::string::npos);
}

TEST_CASE("Spec error: a trim that does not exist within the bounds is an error") {
  // Holding the 58.8 N of net buoyancy needs F5 + F6 = 58.8 N; 20 N each cannot.
  const std::string m = GenerateError(Replace(kValidSpec, "upper = 50.0", "upper = 20.0"));
  CHECK(m.find("FindTrim(): no input within the bounds makes the operating point an equilibrium of koch2017") != std::string::npos);
  CHECK(m.find("widen [inputs] lower/upper") != std::string::npos);
}

TEST_CASE("Spec error: terminal = dare with an unstabilisable pair is an error") {
  // Without the sway thrusters F3, F4 nothing reaches the east position y (roll is uncontrollable).
  std::string text = Replace(kValidSpec, "terminal = \"Q\"", "terminal = \"dare\"");
  text = Replace(text, "upper = 50.0", "upper = 50.0\ndisabled = [\"F3\", \"F4\"]");
  const std::string m = GenerateError(text);
  CHECK(m.find("bad.toml: [weights].terminal = \"dare\": (A, B) is not stabilisable") != std::string::npos);
  CHECK(m.find("mostly state v (sway velocity (body))") != std::string::npos);
  CHECK(m.find("use terminal = \"Q\"") != std::string::npos);
}

TEST_CASE("Spec error: a model output that is not finite at the operating point names the point and the fix") {
  // Surge velocity 1e200 m/s: the quadratic damping X_uu u|u| overflows to -inf.
  const std::string m =
      GenerateError(Replace(kValidSpec, "[horizon]", "[operating_point]\nstate = [1e200, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]\n[horizon]"));
  CHECK(m.find("Generate(): model koch2017 is not finite at the operating point of bad.toml: du/dt = -inf at "
               "[operating_point].state = [1e+200, 0, 0") != std::string::npos);
  CHECK(m.find("move [operating_point].state away from the model's singularities") != std::string::npos);
}

TEST_CASE("Spec error: an unknown key is rejected with the allowed ones") {
  const std::string m = GenerateError(Replace(kValidSpec, "steps = 10", "steps = 10\nstep = 3"));
  CHECK(m.find("[horizon].step: unknown key") != std::string::npos);
  CHECK(m.find("sample_time, steps") != std::string::npos);
}

TEST_CASE("Spec error: a duplicate key is a syntax error with its line") {
  const std::string m = GenerateError(Replace(kValidSpec, "steps = 10", "steps = 10\nsteps = 12"));
  CHECK(m.find("bad.toml:9:") != std::string::npos);
  CHECK(m.find("TOML syntax error") != std::string::npos);
}

TEST_CASE("Spec error: a horizon whose arrays pass the size limit is rejected") {
  const std::string m = GenerateError(Replace(kValidSpec, "steps = 10", "steps = 41"));
  CHECK(m.find("N = 41 gives 246 decision variables") != std::string::npos);
  CHECK(m.find("at most 40 steps") != std::string::npos);
}

TEST_CASE("Spec error: a spec file that does not exist is named") {
  CHECK_THROWS_WITH_AS(ParseSpecFile("/nonexistent/holdfast.toml"), doctest::Contains("cannot read spec file \"/nonexistent/holdfast.toml\""),
                       std::invalid_argument);
}

TEST_CASE("Spec error: an unwritable output folder is named and nothing is written") {
  const GeneratedController g = Generate(ParseSpecText(kValidSpec, "ok.toml"));
  CHECK_THROWS_WITH_AS(WriteFilesAtomically("/proc/holdfast/out", EmitController(g)),
                       doctest::Contains("cannot create the parent folder \"/proc/holdfast\""), std::runtime_error);
}

}  // namespace
}  // namespace holdfast::gen
