#pragma once
/// @file
/// Building text reports (the libraries' Format*Report functions). std only.

#include <string>

namespace graspkit {

/// printf-style formatting appended to `out`, of any length.
void Appendf(std::string* out, const char* format, ...) __attribute__((format(printf, 2, 3)));

}  // namespace graspkit
