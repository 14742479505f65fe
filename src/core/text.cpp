#include "graspkit/core/text.h"

#include <cstdarg>
#include <cstdio>

namespace graspkit {

void Appendf(std::string* out, const char* format, ...) {
  va_list args, again;
  va_start(args, format);
  va_copy(again, args);
  const int n = std::vsnprintf(nullptr, 0, format, args);
  va_end(args);
  if (n > 0) {
    const std::size_t at = out->size();
    out->resize(at + static_cast<std::size_t>(n) + 1);
    std::vsnprintf(&(*out)[at], static_cast<std::size_t>(n) + 1, format, again);
    out->resize(at + static_cast<std::size_t>(n));
  }
  va_end(again);
}

}  // namespace graspkit
