// holdfast-appendix-a2: reproduces the behaviour analysis of Koch (2017), Appendix A.2, on the
// koch2017 model and checks every figure the thesis quotes.
//
//   holdfast-appendix-a2 [--out DIR] [--no-plots]
//
// Prints the table (quantity, thesis, holdfast, tolerance, ok), writes DIR/appendix_a2.csv, the
// time series DIR/surge_max_thrust.csv and DIR/drop_dive.csv, and PNGs of those two runs made by
// scripts/plot_appendix_a2.py (skipped with a warning when /usr/bin/python3 or matplotlib is
// missing). Exit status: 0 if every row is within its tolerance, 1 if not, 2 on an error.

#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "appendix_a2/appendix_a2.hpp"

namespace {

namespace a2 = holdfast::examples::appendix_a2;

constexpr const char* kPython = "/usr/bin/python3";  // Debian's, the one with python3-matplotlib
constexpr const char* kUsage = "usage: holdfast-appendix-a2 [--out DIR] [--no-plots]\n";

std::string ShellQuote(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) {
    if (c == '\'') {
      quoted += "'\\''";
    } else {
      quoted += c;
    }
  }
  return quoted + "'";
}

void PrintTable(const std::vector<a2::Row>& rows) {
  fmt::print("{:<6} {:<54} {:<6} {:<30} {:>10}  {:<52} {}\n", "", "quantity", "unit", "thesis", "holdfast",
             "tolerance", "ok?");
  std::string section;
  for (const a2::Row& row : rows) {
    if (row.section != section) {
      section = row.section;
      fmt::print("{}\n", section);
    }
    fmt::print("{:<6} {:<54} {:<6} {:<30} {:>10.4g}  {:<52} {}\n", "", row.quantity, row.unit, row.thesis, row.value,
               row.tolerance, row.ok() ? "ok" : "FAIL");
  }
}

// Runs the plotting script; returns false (after a warning) when plotting is not possible here.
bool Plot(const std::filesystem::path& out_dir) {
  const std::filesystem::path script = std::filesystem::path(HOLDFAST_SOURCE_DIR) / "scripts" / "plot_appendix_a2.py";
  if (!std::filesystem::exists(kPython)) {
    fmt::print(stderr, "holdfast-appendix-a2: warning: {} not found, no PNGs written (install python3-matplotlib)\n",
               kPython);
    return false;
  }
  const std::string probe = fmt::format("{} -c 'import matplotlib' >/dev/null 2>&1", kPython);
  if (std::system(probe.c_str()) != 0) {
    fmt::print(stderr, "holdfast-appendix-a2: warning: matplotlib missing for {}, no PNGs written "
               "(apt-get install python3-matplotlib)\n", kPython);
    return false;
  }
  const std::string command = fmt::format("{} {} {}", kPython, ShellQuote(script.string()), ShellQuote(out_dir.string()));
  if (std::system(command.c_str()) != 0) {
    throw std::runtime_error(fmt::format("the plotting script failed: {}", command));
  }
  return true;
}

int Run(int argc, char** argv) {
  std::filesystem::path out_dir = "out/appendix_a2";
  bool plots = true;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--out" && i + 1 < argc) {
      out_dir = argv[++i];
    } else if (arg == "--no-plots") {
      plots = false;
    } else if (arg == "--help" || arg == "-h") {
      fmt::print("{}", kUsage);
      return 0;
    } else {
      fmt::print(stderr, "holdfast-appendix-a2: error: unknown argument '{}'\n{}", arg, kUsage);
      return 2;
    }
  }
  std::filesystem::create_directories(out_dir);

  const std::vector<a2::Row> rows = a2::BuildTable();
  PrintTable(rows);
  a2::WriteTableCsv(rows, out_dir / "appendix_a2.csv");

  // The two runs the PNGs show: Fig. A.3 (surge under full thrust, 10 s) and Fig. A.15.
  const a2::Trajectory surge = a2::Simulate(a2::State::Zero(), a2::MaxThrust(a2::Motion::kSurge), 10.0);
  const a2::Trajectory dive = a2::Simulate(a2::DropDiveInitialState(), a2::Input::Zero(), 10.5);
  a2::WriteTrajectoryCsv(surge, out_dir / "surge_max_thrust.csv", 0.01);
  a2::WriteTrajectoryCsv(dive, out_dir / "drop_dive.csv", 0.01);
  fmt::print("\nwrote {}/appendix_a2.csv, surge_max_thrust.csv, drop_dive.csv\n", out_dir.string());
  if (plots && Plot(out_dir)) fmt::print("wrote {}/surge_max_thrust.png, drop_dive.png\n", out_dir.string());

  std::size_t failed = 0;
  for (const a2::Row& row : rows) failed += row.ok() ? 0 : 1;
  if (failed > 0) {
    fmt::print("{} of {} rows outside their tolerance\n", failed, rows.size());
    return 1;
  }
  fmt::print("all {} rows within tolerance\n", rows.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const std::exception& e) {
    fmt::print(stderr, "holdfast-appendix-a2: error: {}\n", e.what());
    return 2;
  }
}
