#include "mcbf/version.hpp"
#include "registry.hpp"

MCBF_BINDING(0, version) { m.attr("__version__") = mcbf::version(); }
