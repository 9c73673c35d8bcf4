// Vehicle files: the BlueROV2 Heavy as loaded, the registry and spec routes, koch2017
// re-expressed as a vehicle file against the Koch2017 model (docs/vehicles.md §4), and one test
// per invalid file, each with its own message naming the file, the field, the value and the fix.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>

#include "holdfast/gen/generate.hpp"
#include "holdfast/gen/model_adapter.hpp"
#include "holdfast/gen/spec.hpp"
#include "holdfast/gen/vehicle_file.hpp"
#include "holdfast/models/koch2017.hpp"
#include "holdfast/models/registry.hpp"

namespace holdfast::gen {
namespace {

const std::string kBlueRov2Path = HOLDFAST_SOURCE_DIR "/models/vehicles/bluerov2_heavy.toml";
const std::string kKochPath = HOLDFAST_SOURCE_DIR "/models/vehicles/koch2017.toml";

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  REQUIRE_MESSAGE(at != std::string::npos, from);
  return text.replace(at, from.size(), to);
}

std::string LoadError(const std::string& text) {
  try {
    ParseVehicleText(text, "bad.toml");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// The BlueROV2 file with only its four horizontal thrusters.
std::string HorizontalOnly() {
  const std::string text = ReadText(kBlueRov2Path);
  return text.substr(0, text.find("[[thruster]]\nname = \"T5\""));
}

std::string WriteTemporary(const std::string& name, const std::string& text) {
  // Per test process: ctest runs the cases of this file in parallel.
  const auto path = std::filesystem::temp_directory_path() / (std::to_string(::getpid()) + "_" + name);
  std::ofstream(path, std::ios::binary) << text;
  return path.string();
}

using Koch = models::Koch2017;
using KochFossen = models::FossenModel<6>;

const KochFossen& KochAsFossen() {
  static const KochFossen model(LoadVehicleFile<6>(kKochPath));
  return model;
}

// The velocity rows (ν̇) of both models at a state, zero thrust and disturbance.
struct Rows {
  Eigen::Matrix<double, 6, 1> koch, fossen;
};
Rows VelocityRows(const Koch::State<double>& x) {
  const Koch::Input<double> zero_thrust = Koch::Input<double>::Zero();
  const Koch::Disturbance<double> zero_w = Koch::Disturbance<double>::Zero();
  return {Koch{}.Derivative<double>(x, zero_thrust, zero_w).head<6>(),
          KochAsFossen().Derivative<double>(x, zero_thrust, zero_w).head<6>()};
}

// Each appendix coefficient is printed to two significant digits (docs/model.md §2), and the
// parameters of koch2017.toml sit inside the intervals those digits allow; so a term that both
// models have agrees to that rounding: 2.5 % (0.2 vs (B − W)/(m + A3) = 0.2034 is the largest, 1.7 %).
constexpr double kRounding = 0.025;

}  // namespace

TEST_CASE("Vehicle file: the BlueROV2 Heavy loads with von Benzon's numbers and a rank-6 allocation") {
  const VehicleFile v = ReadVehicleFile(kBlueRov2Path);
  CHECK(v.name == "bluerov2_heavy");
  CHECK(v.thrusters.size() == 8);
  CHECK(v.weight == doctest::Approx(13.5 * 9.82));
  CHECK(v.buoyancy == doctest::Approx(1000.0 * 9.82 * 0.0134));
  const models::Matrix6d m = v.rigid_body_mass + v.added_mass;
  const models::Vector6d expected_diagonal = (models::Vector6d() << 13.5 + 6.3567, 13.5 + 7.1206, 13.5 + 18.6863,
                                              0.26 + 0.1858, 0.23 + 0.1348, 0.37 + 0.2215).finished();
  CHECK((m.diagonal() - expected_diagonal).cwiseAbs().maxCoeff() <= 1e-12);
  CHECK((m - models::Matrix6d(m.diagonal().asDiagonal())).cwiseAbs().maxCoeff() == 0.0);  // r_G = 0: diagonal
  // The allocation of domain.md §1.1 (from the paper's rotated positions, 4 digits); the file's
  // mirror-symmetric positions differ from it by the rounding of the paper's angles (< 5e-4).
  Eigen::Matrix<double, 6, 8> domain;
  domain << 0.7071, 0.7071, -0.7071, -0.7071, 0, 0, 0, 0,  //
      -0.7071, 0.7071, -0.7071, 0.7071, 0, 0, 0, 0,        //
      0, 0, 0, 0, -1, -1, -1, -1,                          //
      0.0601, -0.0601, 0.0601, -0.0601, -0.218, 0.2178, -0.2176, 0.218,  //
      0.0601, 0.0601, -0.0601, -0.0601, 0.12, 0.1204, -0.1208, -0.12,    //
      -0.1888, 0.1887, 0.1886, -0.1888, 0, 0, 0, 0;
  const models::FossenModel<8> model(ToFossenParameters<8>(v));
  CHECK((model.Allocation() - domain).cwiseAbs().maxCoeff() < 1e-3);
  Eigen::ColPivHouseholderQR<Eigen::Matrix<double, 6, 8>> qr(model.Allocation());
  CHECK(qr.rank() == 6);
  CHECK(v.actuated_dofs.size() == 6);
  for (const auto& t : v.thrusters) {
    CHECK(t.direction.norm() == doctest::Approx(1.0).epsilon(1e-15));
    CHECK(t.lower == -30.0);
    CHECK(t.upper == 30.0);
  }
}

TEST_CASE("Vehicle file: the registry yields a FossenModel<8> for bluerov2_heavy whose parameters come from the file") {
  std::optional<models::FossenModel<8>> found;
  const auto load = [](const char* relative, auto size) {
    return LoadVehicleFile<decltype(size)::value>(RegisteredVehiclePath(relative));
  };
  CHECK(models::VisitModel("bluerov2_heavy", [&found](const auto& m) {
    if constexpr (std::is_same_v<std::decay_t<decltype(m)>, models::FossenModel<8>>) found.emplace(m);
  }, load));
  REQUIRE(found);
  CHECK(std::string(found->info().name) == "bluerov2_heavy");
  CHECK(found->parameters().rigid_body_mass(0, 0) == 13.5);
  // Without a loader only the compiled models are visible.
  CHECK_FALSE(models::VisitModel("bluerov2_heavy", [](const auto&) {}));
  // The generator's adapter: 8 inputs named by the file, its limits, 12 states.
  const ModelAdapter a = FindModel("bluerov2_heavy");
  CHECK(a.num_inputs == 8);
  CHECK(a.inputs[4].name == "T5");
  CHECK(a.input_lower(7) == -30.0);
  CHECK(a.num_states == 12);
  CHECK(FindModel("bluerov2_heavy", 0.08).num_states == 20);  // with thruster lag
}

TEST_CASE("Vehicle file: specs/bluerov2_heavy.toml trims on the vertical thrusters, (W - B)/4 each") {
  const GeneratedController g = Generate(ParseSpecFile(HOLDFAST_SOURCE_DIR "/specs/bluerov2_heavy.toml"));
  const double share = (13.5 * 9.82 - 1000.0 * 9.82 * 0.0134) / 4.0;  // 0.2455 N, pushing up
  for (int i = 0; i < 4; ++i) CHECK(std::abs(g.trim.input(i)) < 1e-12);
  for (int i = 4; i < 8; ++i) CHECK(g.trim.input(i) == doctest::Approx(share).epsilon(1e-12));
  CHECK(g.qp.num_inputs == 8);
}

TEST_CASE("Vehicle file: the generic route [model] name = \"fossen\" reads any vehicle file") {
  // koch2017.toml through a spec: B − W = 59.08 N needs F5 + F6 = 59.08 N (koch2017: 0.2/3.4e-3 = 58.8).
  const std::string spec = "[controller]\nname = \"koch_fossen\"\n[model]\nname = \"fossen\"\nvehicle = \"" + kKochPath +
                           "\"\n[horizon]\nsample_time = 0.2\nsteps = 10\n[weights]\nstate = { x = 5.0, z = 10.0 }\n"
                           "input = 5e-7\n";
  const ControllerSpec s = ParseSpecText(spec, "route.toml");
  CHECK(s.vehicle_file == kKochPath);
  const GeneratedController g = Generate(s);
  CHECK(g.model.name == "koch2017_fossen");
  const double buoyancy_minus_weight = 1000.0 * 9.8 * 0.10602875205865553 - 980.0;
  CHECK(g.trim.input(4) + g.trim.input(5) == doctest::Approx(buoyancy_minus_weight).epsilon(1e-9));
  // A relative vehicle path is resolved against the spec's folder.
  const ControllerSpec relative = ParseSpecText(Replace(spec, kKochPath, "../models/vehicles/koch2017.toml"),
                                                HOLDFAST_SOURCE_DIR "/specs/x.toml");
  CHECK(std::filesystem::equivalent(relative.vehicle_file, kKochPath));
}

TEST_CASE("Koch2017 as a vehicle file: the thrust and disturbance coefficients M^-1 T and M^-1 match the appendix") {
  // Both models are linear in F and w: unit columns give the coefficients exactly.
  const Koch::State<double> x = Koch::State<double>::Zero();
  const Koch::Input<double> no_thrust = Koch::Input<double>::Zero();
  const Koch::Disturbance<double> no_w = Koch::Disturbance<double>::Zero();
  const auto column = [&](const auto& model, int which, int i) {
    Koch::Input<double> thrust = no_thrust;
    Koch::Disturbance<double> w = no_w;
    (which == 0 ? thrust(i) : w(i)) = 1.0;
    return Eigen::Matrix<double, 6, 1>(model.template Derivative<double>(x, thrust, w).template head<6>() -
                                       model.template Derivative<double>(x, no_thrust, no_w).template head<6>());
  };
  for (int which = 0; which < 2; ++which) {
    for (int i = 0; i < 6; ++i) {
      const Eigen::Matrix<double, 6, 1> koch = column(Koch{}, which, i);
      const Eigen::Matrix<double, 6, 1> fossen = column(KochAsFossen(), which, i);
      for (int row = 0; row < 6; ++row) {
        CAPTURE(which);
        CAPTURE(i);
        CAPTURE(row);
        if (koch(row) == 0.0) {
          CHECK(std::abs(fossen(row)) < 1e-15);  // the same zero pattern
        } else {
          CHECK(fossen(row) == doctest::Approx(koch(row)).epsilon(kRounding).scale(0.0));  // relative only
        }
      }
    }
  }
}

TEST_CASE("Koch2017 as a vehicle file: restoring forces agree to the appendix's rounding") {
  for (const double roll : {-0.6, 0.0, 0.3}) {
    for (const double pitch : {-0.8, 0.0, 0.5}) {
      Koch::State<double> x = Koch::State<double>::Zero();
      x(Koch::kRoll) = roll;
      x(Koch::kPitch) = pitch;
      const Rows r = VelocityRows(x);
      for (int row = 0; row < 6; ++row) {
        CAPTURE(roll);
        CAPTURE(pitch);
        CAPTURE(row);
        CHECK(r.fossen(row) == doctest::Approx(r.koch(row)).epsilon(kRounding).scale(1e-12));
      }
    }
  }
}

TEST_CASE("Koch2017 as a vehicle file: linear and quadratic damping agree to the appendix's rounding") {
  for (int dof = 0; dof < 6; ++dof) {
    for (const double speed : {-1.2, -0.3, 0.4, 1.5}) {
      Koch::State<double> x = Koch::State<double>::Zero();
      x(dof) = speed;
      const Rows moving = VelocityRows(x), still = VelocityRows(Koch::State<double>::Zero());
      const Eigen::Matrix<double, 6, 1> koch = moving.koch - still.koch, fossen = moving.fossen - still.fossen;
      CAPTURE(dof);
      CAPTURE(speed);
      CHECK(fossen(dof) == doctest::Approx(koch(dof)).epsilon(kRounding).scale(0.0));
      CHECK(fossen(dof) * speed < 0.0);  // dissipative
    }
  }
}

TEST_CASE("Koch2017 as a vehicle file: the Coriolis terms agree except the Munk moments the appendix omits") {
  // The bilinear part in each pair of velocities (a, b): f(a, b) − f(a, 0) − f(0, b) + f(0, 0),
  // which removes damping (separable per DoF) and restoring (constant).
  // FossenModel's C(ν)ν with diagonal M has, beyond (A.2)–(A.7), the Munk moments
  //   pitch: (m33 − m11)/m55 · u w,   yaw: −(m22 − m11)/m66 · u v   (docs/model.md §3 item 6).
  const models::Matrix6d& m = KochAsFossen().MassMatrix();
  const double munk_pitch = (m(2, 2) - m(0, 0)) / m(4, 4), munk_yaw = -(m(1, 1) - m(0, 0)) / m(5, 5);
  CHECK(munk_pitch == doctest::Approx(3.07).epsilon(0.005));  // 180.5 / 58.8
  const double a = 0.7, b = -0.4;
  int compared = 0;
  for (int i = 0; i < 6; ++i) {
    for (int j = i + 1; j < 6; ++j) {
      Koch::State<double> both = Koch::State<double>::Zero(), first = both, second = both;
      both(i) = first(i) = a;
      both(j) = second(j) = b;
      const auto bilinear = [&](auto pick) {
        return Eigen::Matrix<double, 6, 1>(pick(VelocityRows(both)) - pick(VelocityRows(first)) - pick(VelocityRows(second)) +
                                           pick(VelocityRows(Koch::State<double>::Zero())));
      };
      const Eigen::Matrix<double, 6, 1> koch = bilinear([](const Rows& r) { return r.koch; });
      Eigen::Matrix<double, 6, 1> fossen = bilinear([](const Rows& r) { return r.fossen; });
      if (i == Koch::kSurge && j == Koch::kHeave) {
        CHECK(fossen(Koch::kPitchRate) == doctest::Approx(munk_pitch * a * b).epsilon(1e-12));
        fossen(Koch::kPitchRate) = 0.0;  // the term koch2017 does not have
      }
      if (i == Koch::kSurge && j == Koch::kSway) {
        CHECK(fossen(Koch::kYawRate) == doctest::Approx(munk_yaw * a * b).epsilon(1e-12));
        fossen(Koch::kYawRate) = 0.0;
      }
      for (int row = 0; row < 6; ++row) {
        CAPTURE(i);
        CAPTURE(j);
        CAPTURE(row);
        CHECK(fossen(row) == doctest::Approx(koch(row)).epsilon(kRounding).scale(1e-12));
        compared += koch(row) != 0.0;
      }
    }
  }
  CHECK(compared == 8);  // the eight printed cross terms: 2.6 qw, 2.6 rv, pw, 0.38 ru, pv, 0.38 qu, 0.94 pr, 0.94 pq
}

TEST_CASE("Koch2017 as a vehicle file: the kinematic rows are identical") {
  Koch::State<double> x;
  x << 0.8, -0.2, 0.1, 0.3, -0.25, 0.4, 1.0, -2.0, 3.0, 0.2, -0.3, 0.7;
  const auto koch = Koch{}.Derivative<double>(x, Koch::Input<double>::Zero(), Koch::Disturbance<double>::Zero());
  const auto fossen = KochAsFossen().Derivative<double>(x, Koch::Input<double>::Zero(), Koch::Disturbance<double>::Zero());
  CHECK((koch.tail<6>() - fossen.tail<6>()).cwiseAbs().maxCoeff() <= 1e-15);
  CHECK((Koch{}.Allocation() - KochAsFossen().Allocation()).cwiseAbs().maxCoeff() == 0.0);
}

TEST_CASE("Vehicle file error: a mass matrix that is not positive definite names its eigenvalue and the fix") {
  const std::string m = LoadError(Replace(ReadText(kBlueRov2Path), "18.6863", "-40.0"));
  CHECK(m.find("bad.toml: [added_mass]: M = M_RB + M_A is not positive definite (smallest eigenvalue -26.5") != std::string::npos);
  CHECK(m.find("Fix: give the added masses as positive magnitudes") != std::string::npos);
}

TEST_CASE("Vehicle file error: an asymmetric added-mass matrix names the entries") {
  std::string text = Replace(ReadText(kBlueRov2Path), "diagonal = [6.3567, 7.1206, 18.6863, 0.1858, 0.1348, 0.2215]",
                             "matrix = [[6.3567, 0, 0, 0, 0.5, 0], [0, 7.1206, 0, 0, 0, 0], [0, 0, 18.6863, 0, 0, 0],"
                             " [0, 0, 0, 0.1858, 0, 0], [0, 0, 0, 0, 0.1348, 0], [0, 0, 0, 0, 0, 0.2215]]");
  const std::string m = LoadError(text);
  CHECK(m.find("bad.toml: [added_mass].matrix: M_A is not symmetric: entry (0, 4) = 0.5 but (4, 0) = 0") != std::string::npos);
}

TEST_CASE("Vehicle file error: a non-finite value names the field") {
  const std::string m = LoadError(Replace(ReadText(kBlueRov2Path), "mass = 13.5", "mass = nan"));
  CHECK(m.find("bad.toml: [rigid_body].mass: expected a finite number, got nan. Fix:") != std::string::npos);
  const std::string d = LoadError(Replace(ReadText(kBlueRov2Path), "quadratic = [141.0", "quadratic = [inf"));
  CHECK(d.find("bad.toml: [damping].quadratic[0]: expected a finite number, got inf") != std::string::npos);
}

TEST_CASE("Vehicle file error: thrust limits with lower not below upper name the thruster") {
  const std::string m = LoadError(Replace(ReadText(kBlueRov2Path), "upper = 30.0", "upper = -35.0"));
  CHECK(m.find("bad.toml: [[thruster]] 1 (T1): the lower limit -30 is not below the upper limit -35. Fix: swap or correct") !=
        std::string::npos);
}

TEST_CASE("Vehicle file error: an allocation rank below the actuated DoFs says which") {
  const std::string m = LoadError(HorizontalOnly());
  CHECK(m.find("bad.toml: [[thruster]]: the allocation matrix T (4 thrusters) has rank 3, fewer than the 6 DoFs "
               "[vehicle].actuated lists (surge, sway, heave, roll, pitch, yaw)") != std::string::npos);
  CHECK(m.find("Fix: add or re-orient thrusters, or list only the DoFs the thrusters can actuate") != std::string::npos);
  // Enough rank but the wrong DoF: four horizontal thrusters cannot heave.
  const std::string heave = LoadError(Replace(HorizontalOnly(), "actuated = [\"surge\", \"sway\", \"heave\", \"roll\", \"pitch\", \"yaw\"]",
                                              "actuated = [\"heave\"]"));
  CHECK(heave.find("bad.toml: [vehicle].actuated: \"heave\" is listed, but no thrust combination produces a pure heave force") !=
        std::string::npos);
}

TEST_CASE("Vehicle file error: damping that would add energy is rejected") {
  const std::string m = LoadError(Replace(ReadText(kBlueRov2Path), "linear = [13.7,", "linear = [-13.7,"));
  CHECK(m.find("bad.toml: [damping].linear: D_l would add energy: its symmetric part has the eigenvalue -13.7 < 0") != std::string::npos);
  const std::string q = LoadError(Replace(ReadText(kBlueRov2Path), "quadratic = [141.0", "quadratic = [-141.0"));
  CHECK(q.find("bad.toml: [damping].quadratic[0]: surge damping -141 is negative") != std::string::npos);
}

TEST_CASE("Vehicle file error: unknown keys, zero directions, duplicate names and missing tables") {
  const std::string text = ReadText(kBlueRov2Path);
  CHECK(LoadError(Replace(text, "mass = 13.5", "mass = 13.5\nmas = 1.0")).find("bad.toml: [rigid_body].mas: unknown key") != std::string::npos);
  CHECK(LoadError(Replace(text, "direction = [1.0, -1.0, 0.0]", "direction = [0.0, 0.0, 0.0]"))
            .find("bad.toml: [[thruster]] 1 (T1).direction: is the zero vector") != std::string::npos);
  CHECK(LoadError(Replace(text, "name = \"T2\"", "name = \"T1\"")).find("bad.toml: [[thruster]] 2 (T1).name: \"T1\" is used twice") !=
        std::string::npos);
  CHECK(LoadError(Replace(text, "[hydrostatics]", "[hydrostatic]")).find("bad.toml: [hydrostatic]: unknown table") != std::string::npos);
  CHECK(LoadError("[vehicle]\nname = \"x\"\nactuated = []\n").find("bad.toml: [environment]: missing table") != std::string::npos);
  CHECK(LoadError("[vehicle\n").find("bad.toml:1:") != std::string::npos);
}

TEST_CASE("Vehicle file error: the thruster count must match the model, and the generic route's compiled counts") {
  try {
    LoadVehicleFile<8>(kKochPath);
    FAIL("no error");
  } catch (const std::invalid_argument& e) {
    CHECK(std::string(e.what()).find("koch2017.toml: [[thruster]]: the file has 6 thrusters where 8 are expected") != std::string::npos);
  }
  // (Four horizontal thrusters below the CG reach a pure yaw moment, but no pure surge or sway
  // force: each comes with a roll or pitch moment.)
  const std::string four = WriteTemporary(
      "holdfast_four_thrusters.toml",
      Replace(HorizontalOnly(), "actuated = [\"surge\", \"sway\", \"heave\", \"roll\", \"pitch\", \"yaw\"]", "actuated = [\"yaw\"]"));
  try {
    FindModel("fossen", 0.0, four);
    FAIL("no error");
  } catch (const std::invalid_argument& e) {
    CHECK(std::string(e.what()).find("[[thruster]]: 4 thrusters; the generic vehicle-file route is compiled for 6 or 8 thrusters") !=
          std::string::npos);
  }
  std::filesystem::remove(four);
}

TEST_CASE("Spec error: [model].vehicle needs name = \"fossen\", and \"fossen\" needs a readable vehicle file") {
  const std::string base = "[controller]\nname = \"c\"\n[model]\nname = \"koch2017\"\nvehicle = \"x.toml\"\n[horizon]\n"
                           "sample_time = 0.2\nsteps = 10\n[weights]\nstate = { x = 1.0 }\ninput = 1e-6\n";
  const auto error = [](const std::string& text) {
    try {
      ParseSpecText(text, "bad.toml");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK(error(base).find("bad.toml: [model].vehicle: model \"koch2017\" does not read a vehicle file") != std::string::npos);
  CHECK(error(Replace(Replace(base, "name = \"koch2017\"", "name = \"fossen\""), "vehicle = \"x.toml\"\n", ""))
            .find("bad.toml: [model].vehicle: missing field") != std::string::npos);
  CHECK(error(Replace(base, "name = \"koch2017\"", "name = \"fossen\""))
            .find("ReadVehicleFile(): cannot read vehicle file \"x.toml\"") != std::string::npos);
  // A vehicle file's own error comes through the spec unchanged.
  const std::string bad_file = WriteTemporary("holdfast_bad_vehicle.toml", Replace(ReadText(kBlueRov2Path), "mass = 13.5", "mass = -1.0"));
  const std::string m = error(Replace(Replace(base, "name = \"koch2017\"", "name = \"fossen\""), "x.toml", bad_file));
  CHECK(m.find("[rigid_body].mass: must be positive, got -1") != std::string::npos);
  std::filesystem::remove(bad_file);
}

}  // namespace holdfast::gen
