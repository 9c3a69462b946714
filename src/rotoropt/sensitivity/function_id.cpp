#include "rotoropt/sensitivity/function_id.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <numbers>
#include <stdexcept>

#include "rotoropt/core/angles.hpp"

namespace rotoropt::sensitivity {

namespace {

const std::array<std::string, 6> kLoads = {"Fx4", "Fy4", "Fz4", "Mx4", "My4", "Mz4"};
const std::array<std::string, 4> kTrim = {"theta0", "theta1c", "theta1s", "shaft_tilt"};
const std::string kDamping = "alpha_", kRootFrequency = "omega_stab_", kFrequency = "omega_";

template <class Names>
int place(const Names& names, const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

const std::array<std::string, 4> kTypes = {"collective", "progressive", "regressive", "differential"};

// "<label>_<type>[n]" of a root: the label, the type and the harmonic n (0: not named).
void split_multiblade(FunctionId& id) {
  const std::size_t u = id.label.rfind('_');
  if (u == std::string::npos || u == 0) return;
  std::string type = id.label.substr(u + 1);
  int n = 0;
  std::size_t digits = type.size();
  while (digits > 0 && std::isdigit(static_cast<unsigned char>(type[digits - 1]))) --digits;
  if (digits < type.size()) {
    if (type.size() - digits > 3) return;
    n = std::stoi(type.substr(digits));
    type.resize(digits);
    if (n < 1 || (type != "progressive" && type != "regressive")) return;
  }
  if (place(kTypes, type) < 0) return;
  id.multiblade = type, id.component = n, id.label.resize(u);
}

std::string root_name(const FunctionId& id) {
  if (id.multiblade.empty()) return id.label;
  return id.label + "_" + id.multiblade + (id.component > 0 ? std::to_string(id.component) : std::string());
}

}  // namespace

std::optional<FunctionId> parse_function(const std::string& name) {
  using K = FunctionKind;
  if (name == "objective") return FunctionId{K::objective, 0, {}};
  if (name == "autorotation") return FunctionId{K::autorotation, 0, {}};
  if (const int i = place(kLoads, name); i >= 0) return FunctionId{K::hub_load, i, {}};
  if (const int i = place(kTrim, name); i >= 0) return FunctionId{K::trim, i, {}};
  // omega_stab_ before omega_: the longer prefix wins.
  for (const auto& [prefix, kind] :
       {std::pair{&kRootFrequency, K::root_frequency}, std::pair{&kDamping, K::root_damping},
        std::pair{&kFrequency, K::frequency}})
    if (name.size() > prefix->size() && name.starts_with(*prefix)) {
      FunctionId id{kind, 0, name.substr(prefix->size())};
      if (kind != K::frequency) split_multiblade(id);
      return id;
    }
  return std::nullopt;
}

std::vector<FunctionId> parse_functions(const std::vector<std::string>& names) {
  std::vector<FunctionId> out;
  out.reserve(names.size());
  for (const std::string& n : names) {
    std::optional<FunctionId> id = parse_function(n);
    if (!id) throw std::invalid_argument("sensitivity: unknown function '" + n + "'");
    out.push_back(std::move(*id));
  }
  return out;
}

std::string function_name(const FunctionId& id) {
  switch (id.kind) {
    case FunctionKind::objective:
      return "objective";
    case FunctionKind::hub_load:
      return kLoads.at(static_cast<std::size_t>(id.component));
    case FunctionKind::trim:
      return kTrim.at(static_cast<std::size_t>(id.component));
    case FunctionKind::autorotation:
      return "autorotation";
    case FunctionKind::frequency:
      return kFrequency + id.label;
    case FunctionKind::root_damping:
      return kDamping + root_name(id);
    case FunctionKind::root_frequency:
      return kRootFrequency + root_name(id);
  }
  throw std::invalid_argument("function_name: not a function kind");
}

std::vector<std::string> function_names(const std::vector<FunctionId>& ids) {
  std::vector<std::string> out;
  out.reserve(ids.size());
  for (const FunctionId& id : ids) out.push_back(function_name(id));
  return out;
}

const std::string& trim_name(int component) {
  return kTrim.at(static_cast<std::size_t>(component));
}

bool any_root(const std::vector<FunctionId>& ids) {
  return std::any_of(ids.begin(), ids.end(), [](const FunctionId& f) { return is_root(f); });
}

bool is_multiblade_root(const pipeline::Analysis& a, const FunctionId& id) {
  return is_root(id) && (!id.multiblade.empty() || (a.multiblade && !a.multiblade->fixed_labels.empty()));
}

const stability::MultibladeRoot* multiblade_root(const pipeline::Analysis& a, const FunctionId& id) {
  if (!a.multiblade || !is_root(id)) return nullptr;
  if (!id.multiblade.empty()) return a.multiblade->find(id.label, id.multiblade, id.component);
  const stability::MultibladeRoot* worst = nullptr;
  for (const stability::MultibladeRoot& r : a.multiblade->roots)
    if (r.label == id.label && (!worst || r.real > worst->real)) worst = &r;
  return worst;
}

std::vector<std::string> root_labels(const std::vector<FunctionId>& ids) {
  std::vector<std::string> labels;
  for (const FunctionId& f : ids)
    if (is_root(f) && std::find(labels.begin(), labels.end(), f.label) == labels.end())
      labels.push_back(f.label);
  return labels;
}

std::optional<double> value_of(const pipeline::Analysis& a, const FunctionId& id) {
  if (!a.blade || !a.response || !a.hub)
    throw std::invalid_argument("sensitivity functions: the analysis has no periodic response and hub loads");
  const response::TrimVariables& trim = a.response->trim;
  switch (id.kind) {
    case FunctionKind::objective:
      return a.hub->objective;
    case FunctionKind::hub_load:
      return a.hub->amplitude_Nb[id.component];
    case FunctionKind::trim: {
      const double v[4] = {trim.theta0, trim.theta1c, trim.theta1s, trim.alpha_s};
      return v[id.component] * kDegreesPerRadian;
    }
    case FunctionKind::autorotation:
      return a.autorotation_ratio;
    case FunctionKind::frequency: {
      const int k = place(a.blade->basis.labels, id.label);
      if (k < 0) return std::nullopt;
      return a.blade->basis.omega[k];
    }
    case FunctionKind::root_damping:
    case FunctionKind::root_frequency: {
      if (is_multiblade_root(a, id)) {
        const stability::MultibladeRoot* r = multiblade_root(a, id);
        if (!r) return std::nullopt;
        return id.kind == FunctionKind::root_damping ? r->real : r->imag;
      }
      const stability::StabilityRoot* r = a.stability ? a.stability->find(id.label) : nullptr;
      if (!r) return std::nullopt;
      return id.kind == FunctionKind::root_damping ? r->real : r->imag;
    }
  }
  return std::nullopt;
}

}  // namespace rotoropt::sensitivity
