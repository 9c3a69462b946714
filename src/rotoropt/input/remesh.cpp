#include "rotoropt/input/remesh.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <utility>

#include "rotoropt/core/errors.hpp"
#include "rotoropt/input/plausibility.hpp"

namespace rotoropt::input {

namespace {
void rebroadcast(std::vector<double>& v, int elements, const CaseInput& c, const char* key) {
  if (v.empty()) return;
  if (std::any_of(v.begin(), v.end(), [&](double x) { return x != v.front(); }))
    throw InputError(fmt::format("{}: {}: --elements needs a uniform value (the case gives one per element)",
                                 c.path, key));
  v.assign(elements, v.front());
}
}  // namespace

CaseInput with_elements(const CaseInput& c, int elements) {
  if (elements < 1 || elements > kMaxBladeElements)
    throw InputError(fmt::format("{}: --elements: must be between 1 and {} (got {})", c.path,
                                 kMaxBladeElements, elements));
  CaseInput out = c;
  out.blade.elements = elements;
  out.blade.element_edges.clear();
  for (int e = 0; e <= elements; ++e) out.blade.element_edges.push_back(double(e) / elements);
  DesignInput& d = out.design;
  rebroadcast(d.m_ns, elements, c, "design.m_ns");
  rebroadcast(d.y_ns, elements, c, "design.y_ns");
  rebroadcast(d.y0, elements, c, "design.y0");
  rebroadcast(d.EIy_scale, elements, c, "design.EIy_scale");
  rebroadcast(d.EIz_scale, elements, c, "design.EIz_scale");
  rebroadcast(d.GJ_scale, elements, c, "design.GJ_scale");
  PropertyFactors& f = out.blade.property_factors;
  for (auto [v, key] : {std::pair{&f.mass, "blade.property_factors.mass"},
                        {&f.EIy, "blade.property_factors.EIy"},
                        {&f.EIz, "blade.property_factors.EIz"},
                        {&f.GJ, "blade.property_factors.GJ"},
                        {&f.b_s, "blade.property_factors.b_s"},
                        {&f.h_s, "blade.property_factors.h_s"},
                        {&f.t_b, "blade.property_factors.t_b"},
                        {&f.t_h, "blade.property_factors.t_h"}})
    rebroadcast(*v, elements, c, key);
  if (out.blade.boxbeam) {
    BoxBeamInput& b = *out.blade.boxbeam;
    rebroadcast(b.b_s, elements, c, "blade.boxbeam.b_s");
    rebroadcast(b.h_s, elements, c, "blade.boxbeam.h_s");
    rebroadcast(b.t_b, elements, c, "blade.boxbeam.t_b");
    rebroadcast(b.t_h, elements, c, "blade.boxbeam.t_h");
    if (!b.baseline_b_s.empty()) {
      rebroadcast(b.baseline_b_s, elements, c, "blade.boxbeam.baseline_b_s");
      rebroadcast(b.baseline_h_s, elements, c, "blade.boxbeam.baseline_h_s");
      rebroadcast(b.baseline_t_b, elements, c, "blade.boxbeam.baseline_t_b");
      rebroadcast(b.baseline_t_h, elements, c, "blade.boxbeam.baseline_t_h");
    }
  }
  check_plausible(out);  // the problem size grows with the elements
  return out;
}

}  // namespace rotoropt::input
