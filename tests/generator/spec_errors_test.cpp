// One test per malformed spec: each must fail with its own message that names the file, the
// field, the bad value and the fix, and leave no output behind: an existing --out folder stays
// byte for byte as it was and no staging (.tmp-*) or backup (.old-*) folder remains. Then the
// atomic write itself: a failure while writing, and a successful replacement.
#include <doctest/doctest.h>

#include <filesystem>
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

}  // namespace
}  // namespace holdfast::gen
