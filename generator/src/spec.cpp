#include "holdfast/gen/spec.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include <Eigen/Eigenvalues>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <toml++/toml.h>

#include "holdfast/gen/limits.hpp"
#include "holdfast/gen/model_adapter.hpp"
#include "holdfast/models/registry.hpp"

namespace holdfast::gen {
namespace {

/// Error about one field: "<file>: [table].key: problem. Fix: fix"
[[noreturn]] void Fail(const std::string& path, std::string_view field, const std::string& problem,
                       const std::string& fix) {
  throw std::invalid_argument(fmt::format("{}: {}: {}. Fix: {}", path, field, problem, fix));
}

std::string Describe(const toml::node& node) {
  std::ostringstream out;
  if (node.is_table()) return "a table";
  out << toml::toml_formatter(node);
  std::string text = out.str();
  if (text.size() > 60) text = text.substr(0, 57) + "...";
  return text;
}

std::string Names(const std::vector<Signal>& signals) {
  std::vector<std::string> names;
  for (const auto& s : signals) names.push_back(s.name);
  return fmt::format("{}", fmt::join(names, " "));
}

class SpecReader {
 public:
  SpecReader(const toml::table& root, std::string path) : root_(root), path_(std::move(path)) {}

  const std::string& path() const { return path_; }

  /// Rejects keys of the root (or of `table_name`) that are not in `allowed`.
  void RejectUnknownKeys(const toml::table& table, const std::string& table_name,
                         std::initializer_list<std::string_view> allowed) const {
    for (const auto& [key, node] : table) {
      if (std::find(allowed.begin(), allowed.end(), key.str()) == allowed.end()) {
        std::vector<std::string_view> names(allowed.begin(), allowed.end());
        Fail(path_, table_name.empty() ? fmt::format("[{}]", key.str()) : fmt::format("[{}].{}", table_name, key.str()),
             fmt::format("unknown {} (line {})", table_name.empty() ? "table" : "key", node.source().begin.line),
             fmt::format("remove it or use one of: {}", fmt::join(names, ", ")));
      }
    }
  }

  const toml::table* Table(const std::string& name, bool required) const {
    const toml::node* node = root_.get(name);
    if (node == nullptr) {
      if (required) Fail(path_, fmt::format("[{}]", name), "missing table", fmt::format("add a [{}] table (docs/spec.md)", name));
      return nullptr;
    }
    if (!node->is_table()) Fail(path_, fmt::format("[{}]", name), fmt::format("expected a table, got {}", Describe(*node)),
                                fmt::format("write it as a [{}] section", name));
    return node->as_table();
  }

  static std::string Field(const std::string& table, const std::string& key) { return fmt::format("[{}].{}", table, key); }

  std::string String(const toml::table* table, const std::string& table_name, const std::string& key,
                     const std::string* fallback) const {
    const toml::node* node = table ? table->get(key) : nullptr;
    if (node == nullptr) {
      if (fallback) return *fallback;
      Fail(path_, Field(table_name, key), "missing field", fmt::format("add {} = \"…\" to [{}]", key, table_name));
    }
    if (!node->is_string()) Fail(path_, Field(table_name, key), fmt::format("expected a string, got {}", Describe(*node)),
                                 "quote the value");
    return std::string(*node->value<std::string_view>());
  }

  double Number(const toml::node& node, const std::string& field, const std::string& fix) const {
    if (!node.is_number()) Fail(path_, field, fmt::format("expected a number, got {}", Describe(node)), fix);
    const double value = *node.value<double>();
    if (!std::isfinite(value)) Fail(path_, field, fmt::format("expected a finite number, got {}", value), fix);
    return value;
  }

  double Number(const toml::table* table, const std::string& table_name, const std::string& key,
                const double* fallback, const std::string& fix) const {
    const toml::node* node = table ? table->get(key) : nullptr;
    if (node == nullptr) {
      if (fallback) return *fallback;
      Fail(path_, Field(table_name, key), "missing field", fix);
    }
    return Number(*node, Field(table_name, key), fix);
  }

  long Integer(const toml::table* table, const std::string& table_name, const std::string& key, const long* fallback,
               const std::string& fix) const {
    const toml::node* node = table ? table->get(key) : nullptr;
    if (node == nullptr) {
      if (fallback) return *fallback;
      Fail(path_, Field(table_name, key), "missing field", fix);
    }
    if (!node->is_integer()) Fail(path_, Field(table_name, key), fmt::format("expected an integer, got {}", Describe(*node)), fix);
    return static_cast<long>(*node->value<int64_t>());
  }

  /// One [[constraints]] entry, validated against the model and the horizon.
  ConstraintSpec Constraint(const toml::table& t, const std::string& table_name, const ModelAdapter& model, int horizon) const {
    constexpr double kInfinity = std::numeric_limits<double>::infinity();
    ConstraintSpec c;
    const std::string default_name = table_name;
    c.name = String(&t, table_name, "name", &default_name);
    const std::string where = c.name == table_name ? table_name : fmt::format("{} (\"{}\")", table_name, c.name);
    c.state_coefficients = Eigen::VectorXd::Zero(model.num_states);
    c.input_coefficients = Eigen::VectorXd::Zero(model.num_inputs);
    const auto set = [&](const std::string& signal, double coefficient, const std::string& field) {
      for (int i = 0; i < model.num_states; ++i) {
        if (model.states[static_cast<size_t>(i)].name == signal) { c.state_coefficients(i) = coefficient; return; }
      }
      for (int i = 0; i < model.num_inputs; ++i) {
        if (model.inputs[static_cast<size_t>(i)].name == signal) { c.input_coefficients(i) = coefficient; return; }
      }
      Fail(path_, field, fmt::format("\"{}\" is neither a state nor an input of model {}", signal, model.name),
           fmt::format("use a state ({}) or an input ({})", Names(model.states), Names(model.inputs)));
    };
    const toml::node* signal = t.get("signal");
    const toml::node* combination = t.get("combination");
    if ((signal == nullptr) == (combination == nullptr)) {
      Fail(path_, fmt::format("[{}]", where), signal ? "both signal and combination given" : "neither signal nor combination given",
           "give signal = \"z\" for one state or input, or combination = { theta = 1.0, z = -0.5 } for a linear combination");
    }
    if (signal) {
      set(String(&t, table_name, "signal", nullptr), 1.0, Field(table_name, "signal"));
    } else {
      if (!combination->is_table() || combination->as_table()->empty()) {
        Fail(path_, Field(table_name, "combination"), fmt::format("expected a table of coefficients, got {}", Describe(*combination)),
             "write combination = { theta = 1.0, z = -0.5 } (signal names and their coefficients)");
      }
      for (const auto& [key, value] : *combination->as_table()) {
        const std::string field = fmt::format("[{}].combination.{}", table_name, key.str());
        set(std::string(key.str()), Number(value, field, "give the coefficient as a number"), field);
      }
    }
    if (c.state_coefficients.isZero() && c.input_coefficients.isZero()) {
      Fail(path_, fmt::format("[{}]", where), "every coefficient is zero", "give at least one nonzero coefficient");
    }
    const bool has_lower = t.get("lower") != nullptr, has_upper = t.get("upper") != nullptr;
    if (!has_lower && !has_upper) {
      Fail(path_, fmt::format("[{}]", where), "neither lower nor upper given", "give lower = …, upper = … or both (in the signal's units)");
    }
    c.lower = has_lower ? Number(&t, table_name, "lower", nullptr, "give the bound in the signal's units") : -kInfinity;
    c.upper = has_upper ? Number(&t, table_name, "upper", nullptr, "give the bound in the signal's units") : kInfinity;
    if (!(c.lower <= c.upper)) {
      Fail(path_, fmt::format("[{}]", where), fmt::format("lower = {} is above upper = {}", c.lower, c.upper), "swap or correct the bounds");
    }
    // Steps: states are predicted at 1…N, inputs applied at 0…N−1.
    const bool has_inputs = !c.input_coefficients.isZero(), has_states = !c.state_coefficients.isZero();
    const int first_allowed = has_inputs ? 0 : 1;
    const int last_allowed = has_inputs ? horizon - 1 : horizon;
    c.first_step = has_states && has_inputs ? 1 : first_allowed;
    c.last_step = last_allowed;
    if (const toml::node* steps = t.get("steps")) {
      const toml::array* a = steps->as_array();
      if (a == nullptr || a->size() != 2 || !(*a)[0].is_integer() || !(*a)[1].is_integer()) {
        Fail(path_, Field(table_name, "steps"), fmt::format("expected [first, last] (two integers), got {}", Describe(*steps)),
             fmt::format("give the prediction steps, e.g. steps = [{}, {}]", first_allowed, last_allowed));
      }
      const long first = *(*a)[0].value<int64_t>(), last = *(*a)[1].value<int64_t>();
      if (first < first_allowed || last > last_allowed || first > last) {
        Fail(path_, Field(table_name, "steps"),
             fmt::format("[{}, {}] is not within [{}, {}] in order ({}: states are predicted at steps 1…N = {}, inputs applied "
                         "at 0…N−1)", first, last, first_allowed, last_allowed,
                         has_inputs ? "the row has inputs" : "the row has states only", horizon),
             fmt::format("use first <= last within [{}, {}]", first_allowed, last_allowed));
      }
      c.first_step = static_cast<int>(first);
      c.last_step = static_cast<int>(last);
    }
    c.soft = Bool(&t, table_name, "soft", false, "write soft = true or soft = false");
    for (const char* key : {"weight", "quadratic_weight", "design_violation"}) {
      if (t.get(key) == nullptr) continue;
      if (!c.soft) Fail(path_, Field(table_name, key), "only for soft constraints", "add soft = true or remove the key");
      const double zero = 0.0;
      const double value = Number(&t, table_name, key, &zero, "give a positive number");
      if (!(value > 0.0)) Fail(path_, Field(table_name, key), fmt::format("must be positive, got {}", value),
                               "give a positive number, or leave it out to have it derived (docs/spec.md)");
      (std::string_view(key) == "weight" ? c.weight : std::string_view(key) == "quadratic_weight" ? c.quadratic_weight
                                                                                                   : c.design_violation) = value;
    }
    return c;
  }

  /// A boolean key: `fallback` when absent, else true or false (anything else is refused).
  bool Bool(const toml::table* table, const std::string& table_name, const std::string& key, bool fallback,
            const std::string& fix) const {
    const toml::node* node = table ? table->get(key) : nullptr;
    if (node == nullptr) return fallback;
    if (!node->is_boolean()) Fail(path_, Field(table_name, key), fmt::format("expected true or false, got {}", Describe(*node)), fix);
    return *node->value<bool>();
  }

  /// A vector over named signals: a number (all entries), an array of `size` numbers, or a
  /// table keyed by signal names (missing names take `missing`).
  Eigen::VectorXd SignalVector(const toml::node& node, const std::string& field, const std::vector<Signal>& signals,
                               bool allow_scalar, double missing, const std::string& what) const {
    const int n = static_cast<int>(signals.size());
    Eigen::VectorXd v = Eigen::VectorXd::Constant(n, missing);
    if (node.is_number() && allow_scalar) {
      v.setConstant(Number(node, field, "use a finite number"));
      return v;
    }
    if (const toml::array* array = node.as_array()) {
      if (static_cast<int>(array->size()) != n) {
        Fail(path_, field, fmt::format("expected {} numbers, one per {} ({}), got {}", n, what, Names(signals), array->size()),
             fmt::format("give exactly {} values, or a table keyed by {} name", n, what));
      }
      for (int i = 0; i < n; ++i) v(i) = Number(*array->get(static_cast<size_t>(i)), fmt::format("{}[{}]", field, i),
                                                 "use a finite number");
      return v;
    }
    if (const toml::table* table = node.as_table()) {
      for (const auto& [key, value] : *table) {
        const auto it = std::find_if(signals.begin(), signals.end(), [&](const Signal& s) { return s.name == key.str(); });
        if (it == signals.end()) {
          Fail(path_, fmt::format("{}.{}", field, key.str()), fmt::format("unknown {} name", what),
               fmt::format("use one of: {}", Names(signals)));
        }
        v(static_cast<int>(it - signals.begin())) = Number(value, fmt::format("{}.{}", field, key.str()), "use a finite number");
      }
      return v;
    }
    Fail(path_, field, fmt::format("expected {}an array of {} numbers or a table keyed by {} name, got {}",
                                   allow_scalar ? "a number, " : "", n, what, Describe(node)),
         "see docs/spec.md");
  }

  /// A square weight: a number (scaled identity, if allowed), a diagonal (array or table), or
  /// a full matrix (array of `n` arrays of `n` numbers).
  Eigen::MatrixXd Weight(const toml::node& node, const std::string& field, const std::vector<Signal>& signals,
                         bool allow_scalar, const std::string& what) const {
    const int n = static_cast<int>(signals.size());
    if (const toml::array* array = node.as_array(); array && !array->empty() && array->get(0)->is_array()) {
      if (static_cast<int>(array->size()) != n) {
        Fail(path_, field, fmt::format("a full weight matrix needs {} rows, got {}", n, array->size()),
             fmt::format("give {} rows of {} numbers, or a diagonal", n, n));
      }
      Eigen::MatrixXd m(n, n);
      for (int i = 0; i < n; ++i) {
        const toml::array* row = array->get(static_cast<size_t>(i))->as_array();
        if (row == nullptr || static_cast<int>(row->size()) != n) {
          Fail(path_, fmt::format("{}[{}]", field, i), fmt::format("expected a row of {} numbers", n),
               fmt::format("give {} rows of {} numbers", n, n));
        }
        for (int j = 0; j < n; ++j) m(i, j) = Number(*row->get(static_cast<size_t>(j)), fmt::format("{}[{}][{}]", field, i, j),
                                                     "use a finite number");
      }
      return m;
    }
    return SignalVector(node, field, signals, allow_scalar, 0.0, what).asDiagonal();
  }

  std::vector<int> SignalList(const toml::node& node, const std::string& field, const std::vector<Signal>& signals,
                              const std::string& what) const {
    const toml::array* array = node.as_array();
    if (array == nullptr) Fail(path_, field, fmt::format("expected an array of {} names, got {}", what, Describe(node)),
                               fmt::format("write e.g. {} = [\"{}\"]", field.substr(field.rfind('.') + 1), signals.front().name));
    std::vector<int> indices;
    for (size_t i = 0; i < array->size(); ++i) {
      const toml::node& item = *array->get(i);
      if (!item.is_string()) Fail(path_, fmt::format("{}[{}]", field, i), fmt::format("expected a {} name, got {}", what, Describe(item)),
                                  fmt::format("use one of: {}", Names(signals)));
      const std::string_view name = *item.value<std::string_view>();
      const auto it = std::find_if(signals.begin(), signals.end(), [&](const Signal& s) { return s.name == name; });
      if (it == signals.end()) Fail(path_, fmt::format("{}[{}]", field, i), fmt::format("unknown {} \"{}\"", what, name),
                                    fmt::format("use one of: {}", Names(signals)));
      const int index = static_cast<int>(it - signals.begin());
      if (std::find(indices.begin(), indices.end(), index) != indices.end()) {
        Fail(path_, fmt::format("{}[{}]", field, i), fmt::format("\"{}\" is listed twice", name), "list each name once");
      }
      indices.push_back(index);
    }
    std::sort(indices.begin(), indices.end());
    return indices;
  }

 private:
  const toml::table& root_;
  std::string path_;
};

bool IsIdentifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

bool IsNamespace(const std::string& s) {
  size_t start = 0;
  while (true) {
    const size_t end = s.find("::", start);
    if (!IsIdentifier(s.substr(start, end - start))) return false;
    if (end == std::string::npos) return true;
    start = end + 2;
  }
}

void CheckSymmetricSemidefinite(const std::string& path, const std::string& field, const Eigen::MatrixXd& m,
                                bool strictly, const std::string& fix) {
  const double scale = std::max(1.0, m.cwiseAbs().maxCoeff());
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale) {
    Fail(path, field, "the matrix is not symmetric", "make entry (i, j) equal to entry (j, i)");
  }
  for (int i = 0; i < m.rows(); ++i) {
    if (m(i, i) < 0.0) Fail(path, field, fmt::format("diagonal entry {} is negative ({})", i, m(i, i)),
                            "weights must be non-negative");
  }
  const double lambda_min = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(m, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
  if (strictly ? !(lambda_min > 0.0) : lambda_min < -1e-12 * scale) {
    Fail(path, field,
         fmt::format("the matrix is not positive {}definite (smallest eigenvalue {})", strictly ? "" : "semi-", lambda_min), fix);
  }
}

}  // namespace

ControllerSpec ParseSpecText(const std::string& text, const std::string& path) {
  toml::table root;
  try {
    root = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    throw std::invalid_argument(fmt::format("{}:{}:{}: TOML syntax error: {}. Fix: correct the file (duplicate keys and "
                                            "tables are not allowed)",
                                            path, e.source().begin.line, e.source().begin.column, e.description()));
  }
  SpecReader r(root, path);
  r.RejectUnknownKeys(root, "", {"controller", "model", "operating_point", "horizon", "weights", "inputs", "preview", "offset_free", "estimator", "constraints", "solver"});

  ControllerSpec spec;
  spec.source_path = path;
  spec.source_text = text;

  // [controller]
  const toml::table* controller = r.Table("controller", true);
  r.RejectUnknownKeys(*controller, "controller", {"name", "namespace", "scalar"});
  spec.name = r.String(controller, "controller", "name", nullptr);
  if (!IsIdentifier(spec.name)) Fail(path, "[controller].name", fmt::format("\"{}\" is not a C++ identifier", spec.name),
                                     "use letters, digits and underscores, starting with a letter");
  const std::string default_namespace = "holdfast::generated::" + spec.name;
  spec.cpp_namespace = r.String(controller, "controller", "namespace", &default_namespace);
  if (!IsNamespace(spec.cpp_namespace)) Fail(path, "[controller].namespace", fmt::format("\"{}\" is not a C++ namespace", spec.cpp_namespace),
                                             "use identifiers joined by ::");
  const std::string default_scalar = "double";
  const std::string scalar = r.String(controller, "controller", "scalar", &default_scalar);
  if (scalar == "double") {
    spec.scalar = ScalarType::kDouble;
  } else if (scalar == "float") {
    spec.scalar = ScalarType::kFloat;
  } else {
    Fail(path, "[controller].scalar", fmt::format("\"{}\" is not a scalar type", scalar), "use \"double\" or \"float\"");
  }

  // [model]
  const toml::table* model_table = r.Table("model", true);
  r.RejectUnknownKeys(*model_table, "model", {"name", "thruster_time_constant", "vehicle"});
  spec.model_name = r.String(model_table, "model", "name", nullptr);
  if (model_table->get("vehicle") != nullptr) {
    if (spec.model_name != kVehicleFileModel) {
      Fail(path, "[model].vehicle", fmt::format("model \"{}\" does not read a vehicle file", spec.model_name),
           "set name = \"fossen\" to use the file, or drop vehicle (registered models know their file)");
    }
    const std::string vehicle = r.String(model_table, "model", "vehicle", nullptr);
    spec.vehicle_file = (std::filesystem::path(path).parent_path() / vehicle).lexically_normal().string();
  } else if (spec.model_name == kVehicleFileModel) {
    Fail(path, "[model].vehicle", "missing field", "give the vehicle file, relative to this spec, e.g. vehicle = \"../models/vehicles/koch2017.toml\"");
  }
  const double no_lag = 0.0;
  spec.thruster_time_constant = r.Number(model_table, "model", "thruster_time_constant", &no_lag,
                                         "give the thrusters' first-order time constant in seconds, e.g. 0.1");
  if (spec.thruster_time_constant < 0.0) {
    Fail(path, "[model].thruster_time_constant", fmt::format("must be non-negative (0: ideal thrusters), got {}", spec.thruster_time_constant),
         "give the time constant in seconds, or drop the key for ideal thrusters");
  }
  ModelAdapter model;
  try {
    model = FindModel(spec.model_name, spec.thruster_time_constant, spec.vehicle_file);
  } catch (const std::invalid_argument& e) {
    if (std::string_view(e.what()).rfind("FindModel(): unknown model", 0) != 0) throw;  // a vehicle file's own error
    Fail(path, "[model].name", fmt::format("unknown model \"{}\"", spec.model_name),
         fmt::format("use one of the registered models ({})", models::kModelNames));
  }
  const int nx = model.num_states, nu = model.num_inputs;

  // [operating_point]
  spec.operating_state = Eigen::VectorXd::Zero(nx);
  if (const toml::table* op = r.Table("operating_point", false)) {
    r.RejectUnknownKeys(*op, "operating_point", {"state"});
    if (const toml::node* state = op->get("state")) {
      spec.operating_state = r.SignalVector(*state, "[operating_point].state", model.states, false, 0.0, "state");
    }
  }

  // [horizon]
  const toml::table* horizon = r.Table("horizon", true);
  r.RejectUnknownKeys(*horizon, "horizon", {"sample_time", "steps", "blocks"});
  spec.sample_time = r.Number(horizon, "horizon", "sample_time", nullptr, "set the sample time Ts in seconds, e.g. sample_time = 0.2");
  if (!(spec.sample_time > 0.0)) Fail(path, "[horizon].sample_time", fmt::format("must be positive, got {}", spec.sample_time),
                                      "set the sample time Ts in seconds, e.g. 0.2");
  const long steps = r.Integer(horizon, "horizon", "steps", nullptr, "set the prediction horizon N, e.g. steps = 10");
  if (steps <= 0) Fail(path, "[horizon].steps", fmt::format("must be positive, got {}", steps), "set the prediction horizon N >= 1, e.g. 10");
  if (steps > kMaxHorizonSteps) {
    Fail(path, "[horizon].steps", fmt::format("N = {} is above the limit of {} prediction steps", steps, kMaxHorizonSteps),
         fmt::format("shorten the horizon to at most {} steps or lengthen the sample time", kMaxHorizonSteps));
  }
  // Move blocking: the input is held over each block, so the QP has nu variables per block.
  long decision_stages = steps;
  if (const toml::node* blocks = horizon->get("blocks")) {
    const toml::array* a = blocks->as_array();
    const std::string fix = fmt::format("give the block lengths in prediction steps, positive integers summing to steps = {}, "
                                        "e.g. blocks = [1, 1, 2, 4, ...]", steps);
    if (a == nullptr || a->empty()) Fail(path, "[horizon].blocks", fmt::format("expected an array of integers, got {}", Describe(*blocks)), fix);
    long sum = 0;
    for (size_t k = 0; k < a->size(); ++k) {
      const toml::node& entry = *a->get(k);
      if (!entry.is_integer() || *entry.value<int64_t>() <= 0 || *entry.value<int64_t>() > steps) {
        Fail(path, fmt::format("[horizon].blocks[{}]", k),
             fmt::format("expected a positive integer of at most steps = {}, got {}", steps, Describe(entry)), fix);
      }
      sum += static_cast<long>(*entry.value<int64_t>());
      spec.block_lengths.push_back(static_cast<int>(*entry.value<int64_t>()));
    }
    if (sum != steps) {
      Fail(path, "[horizon].blocks", fmt::format("the {} block lengths sum to {}, not to steps = {}", a->size(), sum, steps), fix);
    }
    decision_stages = static_cast<long>(a->size());
  }
  if (decision_stages * nu > kMaxDecisionVariables) {
    const long nz = decision_stages * nu;
    Fail(path, spec.block_lengths.empty() ? "[horizon].steps" : "[horizon].blocks",
         fmt::format("{} {} give {} decision variables ({} inputs each), more than the limit of {} "
                     "(the emitted Hessian and its inverse would take {} KiB each)",
                     decision_stages, spec.block_lengths.empty() ? "steps" : "blocks", nz, nu, kMaxDecisionVariables, nz * nz * 8 / 1024),
         spec.block_lengths.empty()
             ? fmt::format("shorten the horizon to at most {} steps, lengthen the sample time or hold the input over blocks "
                           "([horizon].blocks, docs/spec.md)", kMaxDecisionVariables / nu)
             : fmt::format("use at most {} blocks (longer ones)", kMaxDecisionVariables / nu));
  }
  spec.horizon = static_cast<int>(steps);

  // [weights]
  const toml::table* weights = r.Table("weights", true);
  r.RejectUnknownKeys(*weights, "weights", {"state", "input", "terminal"});
  const toml::node* q_node = weights->get("state");
  if (q_node == nullptr) Fail(path, "[weights].state", "missing field", fmt::format("give the state weight Q: {} numbers ({})", nx, Names(model.states)));
  spec.state_weight = r.Weight(*q_node, "[weights].state", model.states, false, "state");
  CheckSymmetricSemidefinite(path, "[weights].state", spec.state_weight, false, "Q must be positive semidefinite");
  const toml::node* r_node = weights->get("input");
  if (r_node == nullptr) Fail(path, "[weights].input", "missing field", "give the input weight R, e.g. input = 5e-7");
  spec.input_weight = r.Weight(*r_node, "[weights].input", model.inputs, true, "input");
  CheckSymmetricSemidefinite(path, "[weights].input", spec.input_weight, true,
                             "R must be positive definite: every input needs a positive weight");
  if (const toml::node* t = weights->get("terminal")) {
    if (t->is_string()) {
      const std::string_view kind = *t->value<std::string_view>();
      if (kind == "Q") {
        spec.terminal = TerminalWeight::kStageWeight;
      } else if (kind == "dare") {
        spec.terminal = TerminalWeight::kDare;
      } else {
        Fail(path, "[weights].terminal", fmt::format("\"{}\" is not a terminal weight", kind),
             "use \"Q\", \"dare\" or a matrix (diagonal or full)");
      }
    } else {
      spec.terminal = TerminalWeight::kMatrix;
      spec.terminal_weight = r.Weight(*t, "[weights].terminal", model.states, false, "state");
      CheckSymmetricSemidefinite(path, "[weights].terminal", spec.terminal_weight, false, "Qt must be positive semidefinite");
    }
  }

  // [inputs]
  spec.input_lower = model.input_lower;
  spec.input_upper = model.input_upper;
  if (const toml::table* inputs = r.Table("inputs", false)) {
    r.RejectUnknownKeys(*inputs, "inputs", {"lower", "upper", "disabled", "rate_limit"});
    if (const toml::node* n = inputs->get("rate_limit")) {
      spec.rate_limit = r.SignalVector(*n, "[inputs].rate_limit", model.inputs, true, 0.0, "input");
      for (int i = 0; i < nu; ++i) {
        const std::string& name = model.inputs[static_cast<size_t>(i)].name;
        if (!(spec.rate_limit(i) > 0.0)) {
          const bool unlisted = n->is_table() && !n->as_table()->contains(name);
          Fail(path, "[inputs].rate_limit", fmt::format("the rate limit of {} must be positive, got {}{}", name, spec.rate_limit(i),
                                                        unlisted ? " (not listed in the table)" : ""),
               "give the largest thrust change per sample for every input, e.g. rate_limit = 25.0");
        }
      }
    }
    if (const toml::node* n = inputs->get("lower")) spec.input_lower = r.SignalVector(*n, "[inputs].lower", model.inputs, true, 0.0, "input");
    if (const toml::node* n = inputs->get("upper")) spec.input_upper = r.SignalVector(*n, "[inputs].upper", model.inputs, true, 0.0, "input");
    if (const toml::node* n = inputs->get("disabled")) spec.disabled_inputs = r.SignalList(*n, "[inputs].disabled", model.inputs, "input");
  }
  for (int i = 0; i < nu; ++i) {
    const std::string& name = model.inputs[static_cast<size_t>(i)].name;
    if (spec.input_lower(i) > spec.input_upper(i)) {
      Fail(path, "[inputs]", fmt::format("lower bound {} of {} is above its upper bound {}", spec.input_lower(i), name, spec.input_upper(i)),
           "swap the bounds or correct them");
    }
    if (spec.input_lower(i) < model.input_lower(i) || spec.input_upper(i) > model.input_upper(i)) {
      Fail(path, "[inputs]", fmt::format("bounds [{}, {}] of {} exceed the actuator limits [{}, {}] of model {}", spec.input_lower(i),
                                         spec.input_upper(i), name, model.input_lower(i), model.input_upper(i), model.name),
           "keep the bounds within the actuator limits");
    }
  }

  // [preview]
  if (const toml::table* preview = r.Table("preview", false)) {
    r.RejectUnknownKeys(*preview, "preview", {"channels"});
    if (const toml::node* n = preview->get("channels")) spec.previewed_channels = r.SignalList(*n, "[preview].channels", model.disturbances, "disturbance");
  }

  // [offset_free]
  if (const toml::table* of = r.Table("offset_free", false)) {
    r.RejectUnknownKeys(*of, "offset_free", {"channels", "state_noise", "disturbance_noise", "measurement_noise"});
    spec.offset_free = true;
    spec.estimated_channels.resize(static_cast<size_t>(model.num_disturbances));
    for (int i = 0; i < model.num_disturbances; ++i) spec.estimated_channels[static_cast<size_t>(i)] = i;
    if (const toml::node* n = of->get("channels")) {
      spec.estimated_channels = r.SignalList(*n, "[offset_free].channels", model.disturbances, "disturbance");
      if (spec.estimated_channels.empty()) {
        Fail(path, "[offset_free].channels", "no channel listed", "list the disturbance channels to estimate, or drop [offset_free]");
      }
    }
    std::vector<Signal> estimated;
    for (int c : spec.estimated_channels) estimated.push_back(model.disturbances[static_cast<size_t>(c)]);
    auto variance = [&](const char* key, const std::vector<Signal>& signals, double fallback) {
      const toml::node* n = of->get(key);
      Eigen::VectorXd v = n ? r.SignalVector(*n, fmt::format("[offset_free].{}", key), signals, true, 0.0, "signal")
                            : Eigen::VectorXd::Constant(static_cast<int>(signals.size()), fallback);
      return v;
    };
    spec.state_noise = variance("state_noise", model.states, 1e-8);
    spec.disturbance_noise = variance("disturbance_noise", estimated, 1.0);
    spec.measurement_noise = variance("measurement_noise", model.states, 1e-8);
    auto check = [&](const char* key, const Eigen::VectorXd& v, const std::vector<Signal>& signals, bool zero_allowed,
                     const char* why, const char* fix) {
      for (int i = 0; i < static_cast<int>(v.size()); ++i) {
        if (zero_allowed ? v(i) >= 0.0 : v(i) > 0.0) continue;
        Fail(path, fmt::format("[offset_free].{}", key),
             fmt::format("the variance of {} must be {}, got {}{}", signals[static_cast<size_t>(i)].name,
                         zero_allowed ? "non-negative" : "positive", v(i), why),
             fix);
      }
    };
    check("state_noise", spec.state_noise, model.states, true, "", "use values >= 0, e.g. 1e-8");
    check("disturbance_noise", spec.disturbance_noise, estimated, false, " (a zero variance freezes the estimate)",
          "use values > 0, e.g. 1.0");
    check("measurement_noise", spec.measurement_noise, model.states, false, "", "use values > 0, e.g. 1e-8");
  }

  // [estimator]
  if (const toml::table* est = r.Table("estimator", false)) {
    r.RejectUnknownKeys(*est, "estimator", {"wrench_noise", "state_noise", "initial_std", "max_delay", "gate", "computation_delay"});
    spec.estimator = true;
    auto sigmas = [&](const char* key, const std::vector<Signal>& signals, double fallback, bool zero_allowed, const char* fix) {
      const std::string field = fmt::format("[estimator].{}", key);
      const toml::node* n = est->get(key);
      // A table names some signals; the others keep the default.
      Eigen::VectorXd v = n ? r.SignalVector(*n, field, signals, true, fallback, "signal")
                            : Eigen::VectorXd::Constant(static_cast<int>(signals.size()), fallback);
      for (int i = 0; i < static_cast<int>(v.size()); ++i) {
        if (std::isfinite(v(i)) && (zero_allowed ? v(i) >= 0.0 : v(i) > 0.0)) continue;
        Fail(path, field, fmt::format("the standard deviation of {} must be {}, got {}", signals[static_cast<size_t>(i)].name,
                                      zero_allowed ? "finite and non-negative" : "finite and positive", v(i)),
             fix);
      }
      return v;
    };
    spec.estimator_wrench_noise = sigmas("wrench_noise", model.disturbances, 1.0, true, "use values >= 0 in N or N m, e.g. 1.0");
    spec.estimator_state_noise = sigmas("state_noise", model.states, 1e-4, true, "use values >= 0 in state units, e.g. 1e-4");
    spec.estimator_initial_std = sigmas("initial_std", model.states, 1.0, false, "use values > 0 in state units, e.g. 1.0");
    const long default_delay = 5;
    const long delay = r.Integer(est, "estimator", "max_delay", &default_delay, "give the oldest reading's age in samples, e.g. 5");
    if (delay < 0 || delay > 50) {
      Fail(path, "[estimator].max_delay", fmt::format("must be in [0, 50] samples, got {}", delay),
           "use the largest sensor latency over the sample time, rounded up (the workspace holds max_delay + 1 samples)");
    }
    spec.estimator_max_delay = static_cast<int>(delay);
    const double no_gate = 0.0;
    spec.estimator_gate = r.Number(est, "estimator", "gate", &no_gate, "give the innovation gate in standard deviations, e.g. 5.0");
    if (!(spec.estimator_gate == 0.0 || (spec.estimator_gate >= 1.0 && std::isfinite(spec.estimator_gate)))) {
      Fail(path, "[estimator].gate", fmt::format("must be 0 (no gate) or at least 1 standard deviation, got {}", spec.estimator_gate),
           "use e.g. 5.0, or 0 to fuse every reading");
    }
    spec.estimator_computation_delay = r.Bool(est, "estimator", "computation_delay", false,
                                              "write computation_delay = true when the thrust computed at a sample is applied at the next one");
  }

  // [[constraints]]
  if (const toml::node* node = root.get("constraints")) {
    if (!node->is_array_of_tables()) {
      Fail(path, "[[constraints]]", fmt::format("expected an array of tables, got {}", Describe(*node)),
           "write each constraint as its own [[constraints]] section (docs/spec.md)");
    }
    const auto& list = *node->as_array();
    for (size_t k = 0; k < list.size(); ++k) {
      const toml::table& t = *list[k].as_table();
      const std::string table_name = fmt::format("constraints[{}]", k);
      r.RejectUnknownKeys(t, table_name, {"name", "signal", "combination", "lower", "upper", "steps", "soft", "weight",
                                          "quadratic_weight", "design_violation"});
      spec.constraints.push_back(r.Constraint(t, table_name, model, spec.horizon));
    }
    // The soft QP is in [U; one slack per constraint and step]: its Hessian and inverse are dense
    // too, so the size limit holds for it.
    long slacks = 0;
    for (const ConstraintSpec& c : spec.constraints) slacks += c.last_step - c.first_step + 1;
    if (decision_stages * nu + slacks > kMaxDecisionVariables) {
      Fail(path, "[[constraints]]",
           fmt::format("{} decision variables and {} slacks (one per constraint and prediction step) give a QP of {} variables, "
                       "more than the limit of {}", decision_stages * nu, slacks, decision_stages * nu + slacks,
                       kMaxDecisionVariables),
           fmt::format("constrain fewer prediction steps (each constraint's steps = [first, last]) or fewer blocks: at most {} "
                       "slacks here", std::max(0L, kMaxDecisionVariables - decision_stages * nu)));
    }
  }

  // [solver]
  const toml::table* solver = r.Table("solver", false);
  if (solver) {
    r.RejectUnknownKeys(*solver, "solver",
                        {"max_newton_iterations", "max_gradient_iterations", "max_row_iterations", "tolerance", "accept_float_rounding"});
  }
  // Absent caps are derived from the problem by Generate() (docs/spec.md, [solver]): kDerivedCap.
  const long default_newton = kDerivedCap, default_gradient = kDerivedCap;
  const double default_tolerance = spec.scalar == ScalarType::kDouble ? 1e-6 : 0.3;  // float: docs/solver.md §6
  const long newton = r.Integer(solver, "solver", "max_newton_iterations", &default_newton, "give a count, e.g. 80");
  const long gradient = r.Integer(solver, "solver", "max_gradient_iterations", &default_gradient, "give a count, e.g. 300");
  const bool newton_given = solver && solver->get("max_newton_iterations"), gradient_given = solver && solver->get("max_gradient_iterations");
  if (newton_given && (newton < 0 || newton > kMaxSolverIterations)) Fail(path, "[solver].max_newton_iterations", fmt::format("must be in [0, {}], got {}", kMaxSolverIterations, newton), "use e.g. 80, or leave it out (derived from the problem)");
  if (gradient_given && (gradient < 0 || gradient > kMaxSolverIterations)) Fail(path, "[solver].max_gradient_iterations", fmt::format("must be in [0, {}], got {}", kMaxSolverIterations, gradient), "use e.g. 300, or leave it out (derived from the problem)");
  spec.max_newton_iterations = static_cast<int>(newton);
  spec.max_gradient_iterations = static_cast<int>(gradient);
  const long default_rows = kDerivedCap;
  const long row_budget = r.Integer(solver, "solver", "max_row_iterations", &default_rows, "give a count, e.g. 80");
  if (solver && solver->get("max_row_iterations")) {
    if (spec.constraints.empty()) {
      Fail(path, "[solver].max_row_iterations", "only for a controller with [[constraints]] (it caps their rows solves)",
           "remove it, or add the [[constraints]] it is for");
    }
    if (row_budget < 1 || row_budget > kMaxSolverIterations) {
      Fail(path, "[solver].max_row_iterations", fmt::format("must be in [1, {}], got {}", kMaxSolverIterations, row_budget),
           "use e.g. 80, or leave it out (derived: Nu·N + the number of rows)");
    }
  }
  spec.max_row_iterations = static_cast<int>(row_budget);
  spec.accept_float_rounding = r.Bool(solver, "solver", "accept_float_rounding", false, "write accept_float_rounding = true");
  if (solver && solver->get("accept_float_rounding") && spec.scalar != ScalarType::kFloat) {
    Fail(path, "[solver].accept_float_rounding", "only for scalar = \"float\"", "remove it (a double controller has no float rounding)");
  }
  spec.tolerance = r.Number(solver, "solver", "tolerance", &default_tolerance, "give a tolerance in input units, e.g. 1e-6");
  if (!(spec.tolerance > 0.0)) Fail(path, "[solver].tolerance", fmt::format("must be positive, got {}", spec.tolerance), "use e.g. 1e-6");
  return spec;
}

ControllerSpec ParseSpecFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw std::invalid_argument(fmt::format("ParseSpecFile(): cannot read spec file \"{}\". Fix: check the path passed to --spec", path));
  }
  std::ostringstream text;
  text << in.rdbuf();
  return ParseSpecText(text.str(), path);
}

}  // namespace holdfast::gen
