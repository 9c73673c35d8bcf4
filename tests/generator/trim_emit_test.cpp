#include <doctest/doctest.h>

#include <cstdlib>
#include <cstring>
#include <regex>

#include "holdfast/gen/emit.hpp"
#include "holdfast/gen/generate.hpp"
#include "holdfast/gen/sha256.hpp"
#include "holdfast/gen/spec.hpp"
#include "holdfast/gen/trim.hpp"

namespace holdfast::gen {
namespace {

const GeneratedController& Koch2017() {
  static const GeneratedController g = Generate(ParseSpecFile(HOLDFAST_SOURCE_DIR "/specs/koch2017.toml"));
  return g;
}

TEST_CASE("FindTrim: koch2017 hovers on F5 = F6 = 0.2 / (2 · 3.4e-3) with a residual below 1e-12") {
  const Trim& trim = Koch2017().trim;
  const double expected = 0.2 / (2 * 3.4e-3);
  CHECK(trim.residual < 1e-12);
  for (int i = 0; i < 4; ++i) CHECK(std::abs(trim.input(i)) < 1e-12);
  // Minimum-norm: the equilibrium family F1 = −F2 = a, F3 = −F4 = 0.283a is resolved at a = 0.
  CHECK(trim.input(4) == doctest::Approx(expected).epsilon(1e-13));
  CHECK(trim.input(5) == doctest::Approx(expected).epsilon(1e-13));
}

TEST_CASE("FormatDouble and FormatFloat: shortest round-trip literals") {
  CHECK(FormatDouble(0.1) == "0.1");
  CHECK(FormatDouble(-50.0) == "-50.0");
  CHECK(FormatDouble(5e-7) == "5e-07");
  CHECK(FormatDouble(-0.6666666666666666) == "-0.6666666666666666");
  CHECK(FormatFloat(0.1f) == "0.1f");
  CHECK(FormatFloat(50.0f) == "50.0f");
  CHECK_THROWS_AS(FormatDouble(std::nan("")), std::invalid_argument);
}

TEST_CASE("EmitController: every emitted literal parses back bit-exactly to the in-memory value") {
  const GeneratedController& g = Koch2017();
  const std::vector<EmittedFile> files = EmitController(g);
  const std::string& source = files.at(1).text;
  auto array_values = [&](const std::string& name) {
    const size_t begin = source.find("constexpr Scalar " + name + "[] = {");
    REQUIRE(begin != std::string::npos);
    const size_t end = source.find("};", begin);
    std::string body = source.substr(source.find('{', begin) + 1, end - source.find('{', begin) - 1);
    std::vector<double> values;
    const char* p = body.c_str();
    while (*p) {
      char* next = nullptr;
      const double v = std::strtod(p, &next);
      if (next == p) {
        ++p;
        continue;
      }
      values.push_back(v);
      p = next;
    }
    return values;
  };
  auto check_bits = [&](const std::string& name, const Eigen::MatrixXd& m) {
    CAPTURE(name);
    const std::vector<double> values = array_values(name);
    REQUIRE(values.size() == static_cast<size_t>(m.size()));
    size_t k = 0;
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      for (Eigen::Index j = 0; j < m.cols(); ++j, ++k) {
        CHECK(std::memcmp(&values[k], &m(i, j), sizeof(double)) == 0);
      }
    }
  };
  check_bits("kHessian", g.qp.hessian);
  check_bits("kHessianInverse", g.qp.hessian_inverse);
  check_bits("kStateMap", g.qp.state_map);
  check_bits("kReferenceMap", g.qp.reference_map);
  check_bits("kPreviewMap", g.qp.preview_map);
  check_bits("kConstantTerm", g.qp.constant_term.transpose());
  check_bits("kTrimInput", g.trim.input.transpose());
}

TEST_CASE("EmitController: emitting twice gives identical bytes, with no timestamp or host path") {
  const auto a = EmitController(Koch2017());
  const auto b = EmitController(Generate(ParseSpecFile(HOLDFAST_SOURCE_DIR "/specs/koch2017.toml")));
  REQUIRE(a.size() == b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i].text == b[i].text);
    CHECK(a[i].text.find(HOLDFAST_SOURCE_DIR) == std::string::npos);
    CHECK(a[i].text.find("\r") == std::string::npos);
  }
}

TEST_CASE("Sha256Hex: FIPS 180-4 test vectors") {
  CHECK(Sha256Hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(Sha256Hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

}  // namespace
}  // namespace holdfast::gen
