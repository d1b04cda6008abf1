#include "mcbf/version.hpp"

namespace mcbf {
const char* version() { return "0.1.0"; }
}  // namespace mcbf
