// One test per malformed spec: each must fail with its own message that names the file, the
// field, the bad value and the fix, and leave no output behind: an existing --out folder stays
// byte for byte as it was and no staging (.tmp-*) or backup (.old-*) folder remains. Then the
// atomic write itself: a failure while writing, and a successful replacement.
#include <doctest/doctest.h>

#include <filesystem>
#include <initializer_list>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unistd.h>

#include "holdfast/gen/emit.hpp"
#include "holdfast/gen/generate.hpp"
#include "holdfast/gen/spec.hpp"
#include "holdfast/gen/write.hpp"

namespace holdfast::gen {
namespace {

namespace fs = std::filesystem;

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

// A fresh, empty scratch folder per test process (ctest runs the cases of this file in parallel,
// one process each); the --out folder goes inside it, so anything else found there is a leftover.
fs::path ScratchFolder() {
  const fs::path dir = fs::temp_directory_path() / ("holdfast_spec_errors_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Every regular file under `dir`, by relative path, with its bytes.
std::map<std::string, std::string> Contents(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream in(entry.path(), std::ios::binary);
    files[fs::relative(entry.path(), dir).generic_string()] = std::string(std::istreambuf_iterator<char>(in), {});
  }
  return files;
}

// The entries of `parent` other than `out`: staging or backup folders left behind.
std::string Leftovers(const fs::path& parent, const fs::path& out) {
  std::string names;
  for (const auto& entry : fs::directory_iterator(parent)) {
    if (entry.path().filename() != out.filename()) names += entry.path().filename().string() + " ";
  }
  return names;
}

// An --out folder from an earlier run: a file at the top, one in a subfolder, one empty file.
void PopulateOldOutput(const fs::path& out) {
  fs::create_directories(out / "sub");
  std::ofstream(out / "test_ctl.hpp", std::ios::binary) << "// from an earlier run\n";
  std::ofstream(out / "sub" / "keep.txt", std::ios::binary) << "stale\n";
  std::ofstream(out / "empty.txt", std::ios::binary);
}

// Runs the whole pipeline into an existing, populated --out folder, as holdfast-generate does;
// returns the error. On an error the folder must be untouched; on success it must hold exactly
// the emitted files. Either way nothing else may remain beside it.
std::string GenerateError(const std::string& spec_text) {
  const fs::path parent = ScratchFolder(), out = parent / "out";
  PopulateOldOutput(out);
  const auto before = Contents(out);
  REQUIRE(before.size() == 3);
  std::string message;
  std::vector<EmittedFile> files;
  try {
    const GeneratedController g = Generate(ParseSpecText(spec_text, "bad.toml"));
    files = EmitController(g);
    WriteFilesAtomically(out.string(), files);
  } catch (const std::exception& e) {
    message = e.what();
  }
  if (!message.empty()) {
    CHECK_MESSAGE(Contents(out) == before, "the existing --out folder was changed by a failed generation");
  } else {
    std::map<std::string, std::string> expected;
    for (const EmittedFile& f : files) expected[f.relative_path] = f.text;
    CHECK_MESSAGE(Contents(out) == expected, "the --out folder does not hold exactly the emitted files");
  }
  CHECK_MESSAGE(Leftovers(parent, out).empty(), "left beside --out: " << Leftovers(parent, out));
  fs::remove_all(parent);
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
  CHECK(m.find("41 steps give 246 decision variables") != std::string::npos);
  CHECK(m.find("at most 40 steps") != std::string::npos);
  CHECK(m.find("[horizon].blocks") != std::string::npos);  // the other way out: move blocking
}

// Each case below: its field, the bad value and the fix, in its own message.
void CheckMessage(const std::string& m, std::initializer_list<const char*> parts) {
  CAPTURE(m);
  CHECK(m.rfind("bad.toml: ", 0) == 0);
  for (const char* part : parts) CHECK_MESSAGE(m.find(part) != std::string::npos, part);
}

TEST_CASE("Spec error: move blocks that do not sum to the horizon, are not positive integers or give too many variables") {
  CheckMessage(GenerateError(Replace(kValidSpec, "steps = 10", "steps = 10\nblocks = [2, 3, 4]")),
               {"[horizon].blocks", "sum to 9, not to steps = 10", "positive integers summing to steps = 10"});
  CheckMessage(GenerateError(Replace(kValidSpec, "steps = 10", "steps = 10\nblocks = [5, 0, 5]")),
               {"[horizon].blocks[1]", "expected a positive integer of at most steps = 10, got 0"});
  CheckMessage(GenerateError(Replace(kValidSpec, "steps = 10", "steps = 10\nblocks = [5, 2.5, 2.5]")),
               {"[horizon].blocks[1]", "got 2.5"});
  // An entry beyond steps (which could overflow the sum) is refused by itself.
  CheckMessage(GenerateError(Replace(kValidSpec, "steps = 10", "steps = 10\nblocks = [9223372036854775807, 9223372036854775807, 12]")),
               {"[horizon].blocks[0]", "of at most steps = 10"});
  CheckMessage(GenerateError(Replace(kValidSpec, "steps = 10", "steps = 10\nblocks = 5")),
               {"[horizon].blocks", "expected an array of integers, got 5"});
  CheckMessage(GenerateError(Replace(kValidSpec, "steps = 10", "steps = 10\nblocks = []")),
               {"[horizon].blocks", "expected an array of integers"});
  // 82 steps in 41 blocks of 2: 246 variables, over the limit; 80 in 40 blocks is accepted.
  std::string blocks41 = "[2";
  for (int b = 1; b < 41; ++b) blocks41 += ", 2";
  CheckMessage(GenerateError(Replace(kValidSpec, "steps = 10", "steps = 82\nblocks = " + blocks41 + "]")),
               {"[horizon].blocks", "41 blocks give 246 decision variables", "at most 40 blocks"});
  std::string blocks40 = "[2";
  for (int b = 1; b < 40; ++b) blocks40 += ", 2";
  CHECK(GenerateError(Replace(kValidSpec, "steps = 10", "steps = 80\nblocks = " + blocks40 + "]")).empty());
  CheckMessage(GenerateError(Replace(kValidSpec, "steps = 10", "steps = 401")), {"[horizon].steps", "above the limit of 400"});
}

TEST_CASE("Spec error: constraints whose slacks take the soft QP past the size limit are rejected") {
  // 40 blocks of 2 steps: 240 variables; one soft row over steps 1…80 adds 80 slacks.
  std::string blocks40 = "[2";
  for (int b = 1; b < 40; ++b) blocks40 += ", 2";
  const std::string spec = Replace(kValidSpec, "steps = 10", "steps = 80\nblocks = " + blocks40 + "]") +
                           "[[constraints]]\nname = \"pitch\"\nsignal = \"theta\"\nupper = 0.1\nsoft = true\n";
  CheckMessage(GenerateError(spec), {"[[constraints]]", "240 decision variables and 80 slacks", "QP of 320 variables",
                                     "at most 0 slacks here"});
}

TEST_CASE("Spec error: [solver] iteration caps outside [0, 100000] are rejected") {
  CheckMessage(GenerateError(std::string(kValidSpec) + "[solver]\nmax_newton_iterations = -1\n"),
               {"[solver].max_newton_iterations: must be in [0, 100000], got -1", "Fix: use e.g. 80"});
  CheckMessage(GenerateError(std::string(kValidSpec) + "[solver]\nmax_gradient_iterations = 100001\n"),
               {"[solver].max_gradient_iterations: must be in [0, 100000], got 100001", "Fix: use e.g. 300"});
}

TEST_CASE("Spec error: a [solver] iteration cap that is not an integer is rejected") {
  CheckMessage(GenerateError(std::string(kValidSpec) + "[solver]\nmax_newton_iterations = 80.5\n"),
               {"[solver].max_newton_iterations: expected an integer, got 80.5", "Fix: give a count, e.g. 80"});
  CheckMessage(GenerateError(std::string(kValidSpec) + "[solver]\nmax_gradient_iterations = \"300\"\n"),
               {"[solver].max_gradient_iterations: expected an integer, got '300'", "Fix: give a count, e.g. 300"});
}

TEST_CASE("Spec error: a [solver] tolerance that is not positive is rejected") {
  CheckMessage(GenerateError(std::string(kValidSpec) + "[solver]\ntolerance = 0.0\n"),
               {"[solver].tolerance: must be positive, got 0", "Fix: use e.g. 1e-6"});
  CheckMessage(GenerateError(std::string(kValidSpec) + "[solver]\ntolerance = -1e-6\n"),
               {"[solver].tolerance: must be positive, got -1e-06"});
}

TEST_CASE("Spec error: a [solver] tolerance that is not a finite number is rejected") {
  CheckMessage(GenerateError(std::string(kValidSpec) + "[solver]\ntolerance = inf\n"),
               {"[solver].tolerance: expected a finite number, got inf", "Fix: give a tolerance in input units, e.g. 1e-6"});
  CheckMessage(GenerateError(std::string(kValidSpec) + "[solver]\ntolerance = \"1e-6\"\n"),
               {"[solver].tolerance: expected a number, got '1e-6'", "Fix: give a tolerance"});
}

TEST_CASE("Spec error: an unknown [solver] key lists the allowed ones") {
  CheckMessage(GenerateError(std::string(kValidSpec) + "[solver]\nmax_iterations = 80\n"),
               {"[solver].max_iterations: unknown key", "max_newton_iterations, max_gradient_iterations, max_row_iterations, tolerance"});
}

TEST_CASE("Spec error: a negative rate_limit names the input and the value") {
  CheckMessage(GenerateError(Replace(kValidSpec, "upper = 50.0", "upper = 50.0\nrate_limit = -5.0")),
               {"[inputs].rate_limit: the rate limit of F1 must be positive, got -5", "Fix: give the largest thrust change per sample"});
}

TEST_CASE("Spec error: a zero rate_limit entry names its input") {
  CheckMessage(GenerateError(Replace(kValidSpec, "upper = 50.0", "upper = 50.0\nrate_limit = [25, 25, 0, 25, 25, 25]")),
               {"[inputs].rate_limit: the rate limit of F3 must be positive, got 0", "e.g. rate_limit = 25.0"});
}

TEST_CASE("Spec error: a rate_limit table that leaves out an input says so") {
  CheckMessage(GenerateError(Replace(kValidSpec, "upper = 50.0", "upper = 50.0\nrate_limit = { F1 = 25, F3 = 25 }")),
               {"[inputs].rate_limit: the rate limit of F2 must be positive, got 0 (not listed in the table)", "for every input"});
}

TEST_CASE("Spec error: a rate_limit of the wrong dimension says how many values are expected") {
  CheckMessage(GenerateError(Replace(kValidSpec, "upper = 50.0", "upper = 50.0\nrate_limit = [25, 25, 25]")),
               {"[inputs].rate_limit: expected 6 numbers, one per input (F1 F2 F3 F4 F5 F6), got 3", "Fix: give exactly 6 values"});
}

TEST_CASE("Spec error: a non-finite rate_limit is rejected") {
  CheckMessage(GenerateError(Replace(kValidSpec, "upper = 50.0", "upper = 50.0\nrate_limit = nan")),
               {"[inputs].rate_limit: expected a finite number, got nan", "Fix: use a finite number"});
  CheckMessage(GenerateError(Replace(kValidSpec, "upper = 50.0", "upper = 50.0\nrate_limit = [25, 25, inf, 25, 25, 25]")),
               {"[inputs].rate_limit[2]: expected a finite number, got inf", "Fix: use a finite number"});
}

TEST_CASE("Spec error: a rate_limit that is neither number, array nor table, or names an unknown input, is rejected") {
  CheckMessage(GenerateError(Replace(kValidSpec, "upper = 50.0", "upper = 50.0\nrate_limit = \"fast\"")),
               {"[inputs].rate_limit: expected a number, an array of 6 numbers or a table keyed by input name, got 'fast'",
                "Fix: see docs/spec.md"});
  CheckMessage(GenerateError(Replace(kValidSpec, "upper = 50.0", "upper = 50.0\nrate_limit = { F7 = 25 }")),
               {"[inputs].rate_limit.F7: unknown input name", "Fix: use one of: F1 F2 F3 F4 F5 F6"});
}

TEST_CASE("Spec error: an unknown scalar type is rejected") {
  CheckMessage(GenerateError(Replace(kValidSpec, "name = \"test_ctl\"", "name = \"test_ctl\"\nscalar = \"half\"")),
               {"[controller].scalar: \"half\" is not a scalar type", "Fix: use \"double\" or \"float\""});
  CheckMessage(GenerateError(Replace(kValidSpec, "name = \"test_ctl\"", "name = \"test_ctl\"\nscalar = 32")),
               {"[controller].scalar: expected a string, got 32", "Fix: quote the value"});
}

TEST_CASE("Spec error: a negative thruster_time_constant is rejected") {
  CheckMessage(GenerateError(Replace(kValidSpec, "name = \"koch2017\"", "name = \"koch2017\"\nthruster_time_constant = -0.1")),
               {"[model].thruster_time_constant: must be non-negative (0: ideal thrusters), got -0.1",
                "Fix: give the time constant in seconds, or drop the key for ideal thrusters"});
}

TEST_CASE("Spec error: a thruster_time_constant that is not a finite number is rejected") {
  CheckMessage(GenerateError(Replace(kValidSpec, "name = \"koch2017\"", "name = \"koch2017\"\nthruster_time_constant = nan")),
               {"[model].thruster_time_constant: expected a finite number, got nan", "Fix: give the thrusters' first-order time constant"});
  CheckMessage(GenerateError(Replace(kValidSpec, "name = \"koch2017\"", "name = \"koch2017\"\nthruster_time_constant = \"0.1 s\"")),
               {"[model].thruster_time_constant: expected a number, got '0.1 s'", "e.g. 0.1"});
}

TEST_CASE("Spec error: an unknown [preview] channel lists the known ones") {
  CheckMessage(GenerateError(Replace(kValidSpec, "[\"w1\", \"w5\"]", "[\"w1\", \"w9\"]")),
               {"[preview].channels[1]: unknown disturbance \"w9\"", "Fix: use one of: w1 w2 w3 w4 w5 w6"});
}

TEST_CASE("Spec error: a [preview] channel listed twice is rejected") {
  CheckMessage(GenerateError(Replace(kValidSpec, "[\"w1\", \"w5\"]", "[\"w5\", \"w5\"]")),
               {"[preview].channels[1]: \"w5\" is listed twice", "Fix: list each name once"});
}

TEST_CASE("Spec error: [preview] channels that are not an array of names are rejected") {
  CheckMessage(GenerateError(Replace(kValidSpec, "[\"w1\", \"w5\"]", "\"w1\"")),
               {"[preview].channels: expected an array of disturbance names, got 'w1'", "Fix: write e.g. channels = [\"w1\"]"});
  CheckMessage(GenerateError(Replace(kValidSpec, "[\"w1\", \"w5\"]", "[\"w1\", 5]")),
               {"[preview].channels[1]: expected a disturbance name, got 5", "Fix: use one of: w1"});
}

const std::string kEstimator = std::string(kValidSpec) + "[estimator]\nwrench_noise = 2.0\n";

TEST_CASE("Spec: the [estimator] base spec generates") { CHECK(GenerateError(kEstimator).empty()); }

TEST_CASE("Spec error: [estimator] values out of range name the signal, the value and the fix") {
  CheckMessage(GenerateError(kEstimator + "state_noise = { theta = -1e-4 }\n"),
               {"[estimator].state_noise: the standard deviation of theta must be finite and non-negative, got -0.0001",
                "Fix: use values >= 0 in state units, e.g. 1e-4"});
  CheckMessage(GenerateError(kEstimator + "initial_std = 0.0\n"),
               {"[estimator].initial_std: the standard deviation of u must be finite and positive, got 0", "Fix: use values > 0"});
  CheckMessage(GenerateError(Replace(kEstimator, "wrench_noise = 2.0", "wrench_noise = [1, 1]")),
               {"[estimator].wrench_noise: expected 6 numbers, one per signal (w1 w2 w3 w4 w5 w6), got 2"});
  CheckMessage(GenerateError(kEstimator + "max_delay = 51\n"),
               {"[estimator].max_delay: must be in [0, 50] samples, got 51", "Fix: use the largest sensor latency over the sample time"});
  CheckMessage(GenerateError(kEstimator + "max_delay = 1.5\n"), {"[estimator].max_delay: expected an integer"});
  CheckMessage(GenerateError(kEstimator + "gate = 0.5\n"),
               {"[estimator].gate: must be 0 (no gate) or at least 1 standard deviation, got 0.5", "Fix: use e.g. 5.0"});
  CheckMessage(GenerateError(kEstimator + "sensors = 1\n"), {"[estimator].sensors", "unknown"});
  CheckMessage(GenerateError(kEstimator + "computation_delay = 1\n"),
               {"[estimator].computation_delay: expected true or false", "Fix: write computation_delay = true"});
}

const std::string kOffsetFree = std::string(kValidSpec) + "[offset_free]\nchannels = [\"w1\", \"w3\"]\n";

TEST_CASE("Spec: the offset-free base spec generates") { CHECK(GenerateError(kOffsetFree).empty()); }

TEST_CASE("Spec error: [offset_free] with no channel is rejected") {
  CheckMessage(GenerateError(Replace(kOffsetFree, "[\"w1\", \"w3\"]", "[]")),
               {"[offset_free].channels: no channel listed", "Fix: list the disturbance channels to estimate, or drop [offset_free]"});
}

TEST_CASE("Spec error: an unknown or repeated [offset_free] channel is rejected") {
  CheckMessage(GenerateError(Replace(kOffsetFree, "[\"w1\", \"w3\"]", "[\"w1\", \"wind\"]")),
               {"[offset_free].channels[1]: unknown disturbance \"wind\"", "Fix: use one of: w1 w2 w3 w4 w5 w6"});
  CheckMessage(GenerateError(Replace(kOffsetFree, "[\"w1\", \"w3\"]", "[\"w3\", \"w3\"]")),
               {"[offset_free].channels[1]: \"w3\" is listed twice", "Fix: list each name once"});
}

TEST_CASE("Spec error: a negative [offset_free] state_noise names the state and the value") {
  CheckMessage(GenerateError(kOffsetFree + "state_noise = { theta = -1e-8 }\n"),
               {"[offset_free].state_noise: the variance of theta must be non-negative, got -1e-08", "Fix: use values >= 0"});
}

TEST_CASE("Spec error: a zero [offset_free] disturbance_noise names the channel") {
  CheckMessage(GenerateError(kOffsetFree + "disturbance_noise = [1.0, 0.0]\n"),
               {"[offset_free].disturbance_noise: the variance of w3 must be positive, got 0 (a zero variance freezes the estimate)",
                "Fix: use values > 0, e.g. 1.0"});
}

TEST_CASE("Spec error: an [offset_free] disturbance_noise with one value per model channel, not per estimated one, is rejected") {
  CheckMessage(GenerateError(kOffsetFree + "disturbance_noise = [1, 1, 1, 1, 1, 1]\n"),
               {"[offset_free].disturbance_noise: expected 2 numbers, one per signal (w1 w3), got 6", "Fix: give exactly 2 values"});
}

TEST_CASE("Spec error: a zero [offset_free] measurement_noise names the state") {
  CheckMessage(GenerateError(kOffsetFree + "measurement_noise = 0.0\n"),
               {"[offset_free].measurement_noise: the variance of u must be positive, got 0", "Fix: use values > 0, e.g. 1e-8"});
}

TEST_CASE("Spec error: an unknown [offset_free] key lists the allowed ones") {
  CheckMessage(GenerateError(kOffsetFree + "process_noise = 1.0\n"),
               {"[offset_free].process_noise: unknown key", "channels, state_noise, disturbance_noise, measurement_noise"});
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

TEST_CASE("Write: a file that fails after an earlier one was written leaves the existing folder as it was, nothing beside it") {
  const fs::path parent = ScratchFolder(), out = parent / "out";
  PopulateOldOutput(out);
  const auto before = Contents(out);
  // The staging folder has no subfolder "missing": a.hpp is written, then b.hpp cannot be opened.
  const std::vector<EmittedFile> files{{"test_ctl.hpp", "new\n"}, {"missing/b.hpp", "new b\n"}};
  CHECK_THROWS_WITH_AS(WriteFilesAtomically(out.string(), files),
                       doctest::Contains(("WriteFilesAtomically(): writing \"" + (parent / "out.tmp-").string()).c_str()), std::runtime_error);
  CHECK(Contents(out) == before);
  CHECK_MESSAGE(Leftovers(parent, out).empty(), Leftovers(parent, out));
  // Without an earlier folder none appears.
  fs::remove_all(out);
  CHECK_THROWS_AS(WriteFilesAtomically(out.string(), files), std::runtime_error);
  CHECK_FALSE(fs::exists(out));
  CHECK_MESSAGE(fs::is_empty(parent), Leftovers(parent, out));
  fs::remove_all(parent);
}

TEST_CASE("Write: a successful write replaces an existing folder completely, with or without a trailing slash") {
  const std::vector<EmittedFile> files{{"test_ctl.hpp", "// new hpp\n"}, {"test_ctl.cpp", "// new cpp\n"}};
  const std::map<std::string, std::string> expected{{"test_ctl.hpp", "// new hpp\n"}, {"test_ctl.cpp", "// new cpp\n"}};
  for (const std::string suffix : {"", "/"}) {
    CAPTURE(suffix);
    const fs::path parent = ScratchFolder(), out = parent / "out";
    PopulateOldOutput(out);
    WriteFilesAtomically(out.string() + suffix, files);
    CHECK(Contents(out) == expected);  // sub/keep.txt and empty.txt are gone, test_ctl.hpp replaced
    CHECK_MESSAGE(Leftovers(parent, out).empty(), Leftovers(parent, out));
    fs::remove_all(out);  // and into a folder that does not exist yet
    WriteFilesAtomically(out.string() + suffix, files);
    CHECK(Contents(out) == expected);
    CHECK_MESSAGE(Leftovers(parent, out).empty(), Leftovers(parent, out));
    fs::remove_all(parent);
  }
}

TEST_CASE("Write: an --out that is a file, or an emitted path outside the folder, is rejected before anything is written") {
  const fs::path parent = ScratchFolder(), out = parent / "out";
  std::ofstream(out, std::ios::binary) << "not a folder\n";
  CHECK_THROWS_WITH_AS(WriteFilesAtomically(out.string(), {{"a.hpp", "a\n"}}),
                       doctest::Contains(("\"" + out.string() + "\" exists and is not a folder. Fix: ").c_str()), std::runtime_error);
  CHECK(fs::is_regular_file(out));
  CHECK(Leftovers(parent, out).empty());
  fs::remove(out);
  for (const std::string bad : {"../escape.hpp", "/tmp/escape.hpp", "", "sub/../../escape.hpp"}) {
    CAPTURE(bad);
    PopulateOldOutput(out);
    const auto before = Contents(out);
    CHECK_THROWS_WITH_AS(WriteFilesAtomically(out.string(), {{"a.hpp", "a\n"}, {bad, "x\n"}}),
                         doctest::Contains(("WriteFilesAtomically(): file 2 has the path \"" + bad + "\"").c_str()),
                         std::invalid_argument);
    CHECK(Contents(out) == before);
    CHECK_MESSAGE(Leftovers(parent, out).empty(), Leftovers(parent, out));
    fs::remove_all(out);
  }
  fs::remove_all(parent);
}

TEST_CASE("Spec [solver]: left-out caps are derived from the problem (2 Nz, 3 sqrt(cond H), at least 80 / 300)") {
  CHECK(DerivedNewtonCap(30) == 80);
  CHECK(DerivedNewtonCap(160) == 320);
  CHECK(DerivedNewtonCap(240) == 480);
  CHECK(DerivedGradientCap(1.0) == 300);
  CHECK(DerivedGradientCap(1.8e6) == 4025);  // ceil(3 · 1341.64)
  const GeneratedController g = Generate(ParseSpecText(Replace(kValidSpec, "steps = 10", "steps = 30"), "derived.toml"));
  CHECK(g.newton_cap_derived);
  CHECK(g.gradient_cap_derived);
  CHECK(g.spec.max_newton_iterations == 360);
  CHECK(g.spec.max_gradient_iterations == DerivedGradientCap(g.qp.eigenvalue_max / g.qp.eigenvalue_min));
  CHECK(g.worst_case_matvecs == 2.0 * 360 + g.spec.max_gradient_iterations + 10.0);
  // Given caps are kept as they are.
  const GeneratedController given = Generate(ParseSpecText(std::string(kValidSpec) + "[solver]\nmax_newton_iterations = 7\n", "given.toml"));
  CHECK(!given.newton_cap_derived);
  CHECK(given.spec.max_newton_iterations == 7);
  CHECK(given.gradient_cap_derived);
}

TEST_CASE("Spec [solver]: a float controller whose conditioning defeats the float tolerance is refused, with the numbers and the remedies") {
  // The BlueROV2 Heavy at N = 20, Ts = 0.1 s: cond(H) ≈ 1.8e6, u cond(H) |30 N · √8| ≈ 9 N ≫ 0.3 N.
  const std::string rov = R"(
[controller]
name = "rov_float"
scalar = "float"
[model]
name = "bluerov2_heavy"
[horizon]
sample_time = 0.1
steps = 20
[weights]
state = { x = 1e4, y = 1e4, z = 1e4, phi = 3000.0, theta = 3000.0, psi = 3000.0 }
input = 1e-3
terminal = "dare"
[inputs]
lower = -30.0
upper = 30.0
[preview]
channels = ["w5"]
)";
  const std::string m = GenerateError(rov);
  CHECK(m.find("bad.toml: [controller].scalar = \"float\": cond(H) = 1.8e+06 makes float rounding alone worth about 9.") == 0);
  CHECK(m.find("above the tolerance 0.3") != std::string::npos);
  CHECK(m.find("Fix: use scalar = \"double\", a shorter horizon") != std::string::npos);
  CHECK(m.find("[solver].accept_float_rounding = true") != std::string::npos);
  // The override generates it, and says what the floor is.
  const GeneratedController g = Generate(ParseSpecText(rov + "[solver]\naccept_float_rounding = true\n", "accepted.toml"));
  CHECK(g.float_rounding_floor == doctest::Approx(9.1).epsilon(0.02));
  // The thesis's float controller is below its tolerance (0.1 N): 0.09 N.
  const GeneratedController koch = Generate(ParseSpecFile(HOLDFAST_SOURCE_DIR "/specs/koch2017_float.toml"));
  CHECK(koch.float_rounding_floor < koch.spec.tolerance);
  CHECK(GenerateError(std::string(kValidSpec) + "[solver]\naccept_float_rounding = true\n")
            .find("[solver].accept_float_rounding: only for scalar = \"float\"") != std::string::npos);
}

}  // namespace
}  // namespace holdfast::gen
