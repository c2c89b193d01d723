// The parameters a system's sweep or branch may vary, by path (gearrattle/system_continuation.h).
#include <charconv>
#include <cmath>
#include <optional>
#include <string>

#include "gearrattle/system_continuation.h"

namespace gearrattle::core {
namespace {

using Kind = SystemParameter::Kind;

constexpr const char* kForms =
    "frequency_hz, excitation_scale, clearances[I].upper|lower|stiffness|damping (I an index "
    "or a name), mass|stiffness|damping[I][J] or initial_state.q|v[I] (I an index or a "
    "coordinate's name)";

// "[text]" at the front of `rest`: the text, and `rest` moved past it.
std::optional<std::string_view> Bracketed(std::string_view* rest) {
  if (rest->empty() || rest->front() != '[') return std::nullopt;
  const std::size_t close = rest->find(']');
  if (close == std::string_view::npos) return std::nullopt;
  const std::string_view inside = rest->substr(1, close - 1);
  rest->remove_prefix(close + 1);
  return inside;
}

std::optional<int> IndexIn(std::string_view text, int size) {
  int value = -1;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || value < 0 || value >= size) {
    return std::nullopt;
  }
  return value;
}

std::optional<SystemParameter> Parse(std::string_view path, const SystemModel& system,
                                     std::string* why) {
  if (path == "frequency_hz" || path == "forcing.frequency_hz") return SystemParameter::FrequencyHz();
  if (path == "excitation_scale") return SystemParameter::ExcitationScale();
  std::string_view rest = path;
  const int n = system.size();
  for (const auto& [name, kind] : {std::pair{"mass", Kind::kMass},
                                   std::pair{"stiffness", Kind::kStiffness},
                                   std::pair{"damping", Kind::kDamping}}) {
    if (!rest.starts_with(name) || rest.size() == std::string_view(name).size() ||
        rest[std::string_view(name).size()] != '[') {
      continue;
    }
    rest.remove_prefix(std::string_view(name).size());
    const std::optional<std::string_view> i = Bracketed(&rest);
    const std::optional<std::string_view> j = i ? Bracketed(&rest) : std::nullopt;
    if (!j || !rest.empty()) return std::nullopt;
    const std::optional<int> row = IndexIn(*i, n), column = IndexIn(*j, n);
    if (!row || !column) {
      *why = "row and column in [0, " + std::to_string(n - 1) + "]";
      return std::nullopt;
    }
    SystemParameter p;
    p.kind = kind;
    p.row = *row;
    p.column = *column;
    return p;
  }
  for (const auto& [prefix, kind] : {std::pair{"initial_state.q[", Kind::kInitialQ},
                                     std::pair{"initial_state.v[", Kind::kInitialV}}) {
    if (!rest.starts_with(prefix)) continue;
    rest.remove_prefix(std::string_view(prefix).size() - 1);
    const std::optional<std::string_view> which = Bracketed(&rest);
    if (!which || !rest.empty()) return std::nullopt;
    std::optional<int> index = IndexIn(*which, n);
    for (int i = 0; !index && i < n; ++i) {
      if (system.coordinates[static_cast<std::size_t>(i)] == *which) index = i;
    }
    if (!index) {
      *why = "a coordinate of the system: an index in [0, " + std::to_string(n - 1) +
             "] or a coordinate's name";
      return std::nullopt;
    }
    SystemParameter p;
    p.kind = kind;
    p.index = *index;
    return p;
  }
  if (!rest.starts_with("clearances[")) return std::nullopt;
  rest.remove_prefix(std::string_view("clearances").size());
  const std::optional<std::string_view> which = Bracketed(&rest);
  if (!which) return std::nullopt;
  const int count = static_cast<int>(system.clearances.size());
  std::optional<int> index = IndexIn(*which, count);
  for (int e = 0; !index && e < count; ++e) {
    if (system.clearances[static_cast<std::size_t>(e)].name == *which) index = e;
  }
  if (!index) {
    *why = "a clearance of the system: an index in [0, " + std::to_string(count - 1) +
           "] or a clearance's name";
    return std::nullopt;
  }
  const ClearanceSpec& c = system.clearances[static_cast<std::size_t>(*index)];
  SystemParameter p;
  p.index = *index;
  if (rest == ".upper" || rest == ".lower") {
    const bool upper = rest == ".upper";
    if (!(upper ? c.upper : c.lower)) {
      *why = "a stop clearance " + std::to_string(*index) + " has (it has no " +
             std::string(rest.substr(1)) + " stop)";
      return std::nullopt;
    }
    p.kind = upper ? Kind::kClearanceUpper : Kind::kClearanceLower;
  } else if (rest == ".stiffness") {
    p.kind = Kind::kClearanceStiffness;
  } else if (rest == ".damping") {
    p.kind = Kind::kClearanceDamping;
  } else {
    return std::nullopt;
  }
  return p;
}

}  // namespace

SystemParameter ParseSystemParameter(std::string_view path, const SystemModel& system,
                                     const std::string& field) {
  std::string why;
  if (const std::optional<SystemParameter> p = Parse(path, system, &why)) return *p;
  throw InvalidInputError({{field, "'" + std::string(path) + "'", why.empty() ? kForms : why, {}}});
}

std::string ToString(const SystemParameter& p) {
  const std::string clearance = "clearances[" + std::to_string(p.index) + "]";
  const std::string entry = "[" + std::to_string(p.row) + "][" + std::to_string(p.column) + "]";
  switch (p.kind) {
    case Kind::kFrequencyHz: return "frequency_hz";
    case Kind::kExcitationScale: return "excitation_scale";
    case Kind::kClearanceUpper: return clearance + ".upper";
    case Kind::kClearanceLower: return clearance + ".lower";
    case Kind::kClearanceStiffness: return clearance + ".stiffness";
    case Kind::kClearanceDamping: return clearance + ".damping";
    case Kind::kMass: return "mass" + entry;
    case Kind::kStiffness: return "stiffness" + entry;
    case Kind::kDamping: return "damping" + entry;
    case Kind::kInitialQ: return "initial_state.q[" + std::to_string(p.index) + "]";
    case Kind::kInitialV: return "initial_state.v[" + std::to_string(p.index) + "]";
  }
  return "unknown";
}

namespace {

// The matrix a parameter's entry is in, or null; an omitted (zero) matrix is made N x N.
SystemModel::Matrix* MatrixOf(SystemModel* s, const SystemParameter& p) {
  SystemModel::Matrix* m = p.kind == Kind::kMass        ? &s->mass
                           : p.kind == Kind::kStiffness ? &s->stiffness
                           : p.kind == Kind::kDamping   ? &s->damping
                                                        : nullptr;
  const auto n = static_cast<std::size_t>(s->size());
  if (m != nullptr && m->empty()) m->assign(n, std::vector<double>(n, 0.0));
  return m;
}

double& At(SystemModel::Matrix* m, int row, int column) {
  return (*m)[static_cast<std::size_t>(row)][static_cast<std::size_t>(column)];
}

}  // namespace

double ValueIn(const SystemModel& system, const SystemParameter& p) {
  if (p.IsInitialState()) return NAN;
  SystemModel copy = system;
  if (SystemModel::Matrix* m = MatrixOf(&copy, p)) return At(m, p.row, p.column);
  const ClearanceSpec* c = p.kind == Kind::kFrequencyHz || p.kind == Kind::kExcitationScale
                               ? nullptr
                               : &system.clearances[static_cast<std::size_t>(p.index)];
  switch (p.kind) {
    case Kind::kFrequencyHz: return system.forcing.frequency_hz;
    case Kind::kExcitationScale: return 1.0;
    case Kind::kClearanceUpper: return c->upper.value_or(NAN);
    case Kind::kClearanceLower: return c->lower.value_or(NAN);
    case Kind::kClearanceStiffness: return c->stiffness;
    case Kind::kClearanceDamping: return c->damping;
    default: return NAN;
  }
}

void StartAt(const SystemParameter& p, double value, int coordinates, std::vector<double>* q,
             std::vector<double>* v) {
  if (!p.IsInitialState()) return;
  std::vector<double>& entries = p.kind == Kind::kInitialQ ? *q : *v;
  if (entries.empty()) entries.assign(static_cast<std::size_t>(coordinates), 0.0);
  entries[static_cast<std::size_t>(p.index)] = value;
}

SystemModel SystemAt(const SystemModel& system, const SystemParameter& p, double value) {
  SystemModel out = system;
  if (p.IsInitialState()) return out;
  if (SystemModel::Matrix* m = MatrixOf(&out, p)) {
    At(m, p.row, p.column) = value;
    At(m, p.column, p.row) = value;  // the mirror: the matrix stays symmetric
    return out;
  }
  switch (p.kind) {
    case Kind::kFrequencyHz: out.forcing.frequency_hz = value; break;
    case Kind::kExcitationScale:
      for (SystemHarmonic& h : out.forcing.harmonics) {
        for (double& a : h.amplitude) a *= value;
      }
      break;
    default: {
      ClearanceSpec& c = out.clearances[static_cast<std::size_t>(p.index)];
      if (p.kind == Kind::kClearanceUpper) c.upper = value;
      if (p.kind == Kind::kClearanceLower) c.lower = value;
      if (p.kind == Kind::kClearanceStiffness) c.stiffness = value;
      if (p.kind == Kind::kClearanceDamping) c.damping = value;
    }
  }
  return out;
}

}  // namespace gearrattle::core
