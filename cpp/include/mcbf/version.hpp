#pragma once

namespace mcbf {
/// The library's version, "major.minor.patch".
const char* version();
}  // namespace mcbf
