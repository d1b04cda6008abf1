// The pybind11 module mcbf._core. Each concept binds itself in its own bind_*.cpp.
#include "registry.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "mcbf C++ core: models, integration, linearisation, geometry, QP, barriers, MPC, controller";
  mcbf::bindings::bind_all(m);
}
