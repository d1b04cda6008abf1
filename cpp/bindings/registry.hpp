#pragma once
// Each cpp/bindings/bind_*.cpp registers one concept's bindings with MCBF_BINDING(order, name);
// module.cpp runs them in `order` (a type must be bound before a later binding uses it).
// Orders: 10 models, 20 qp, 30 barriers, 40 safety filter, 48 reference, 50 mpc, 55 controller, 60 sim.
// Each type is bound before any signature uses it, so docstrings and stubs name Python types.

#include <pybind11/pybind11.h>

#include <algorithm>
#include <vector>

namespace mcbf::bindings {

using BindFunction = void (*)(pybind11::module_&);

struct Registration {
  int order;
  const char* name;
  BindFunction bind;
};

inline std::vector<Registration>& registrations() {
  static std::vector<Registration> all;
  return all;
}

struct Registrar {
  Registrar(int order, const char* name, BindFunction bind) { registrations().push_back({order, name, bind}); }
};

inline void bind_all(pybind11::module_& m) {
  auto all = registrations();
  std::stable_sort(all.begin(), all.end(),
                   [](const Registration& a, const Registration& b) { return a.order < b.order; });
  for (const Registration& r : all) r.bind(m);
}

}  // namespace mcbf::bindings

#define MCBF_BINDING(order, name)                                                                  \
  static void mcbf_bind_##name(pybind11::module_& m);                                              \
  static const ::mcbf::bindings::Registrar mcbf_registrar_##name(order, #name, &mcbf_bind_##name); \
  static void mcbf_bind_##name(pybind11::module_& m)
