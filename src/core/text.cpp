#include "graspkit/core/text.h"

#include <cctype>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace graspkit {
namespace {

bool IsContinuation(unsigned char c) { return (c & 0xC0) == 0x80; }

// The length of the valid, printable UTF-8 sequence at the start of `s` (2 to 4 bytes), or 0
// when it is not one (a stray byte, an overlong form, a surrogate, a C1 control U+0080..U+009F).
std::size_t Utf8SequenceLength(std::string_view s) {
  const auto b = [&](std::size_t i) { return static_cast<unsigned char>(s[i]); };
  const unsigned char lead = b(0);
  std::size_t n = 0;
  if (lead >= 0xC2 && lead <= 0xDF) {
    n = 2;
  } else if (lead >= 0xE0 && lead <= 0xEF) {
    n = 3;
  } else if (lead >= 0xF0 && lead <= 0xF4) {
    n = 4;
  } else {
    return 0;
  }
  if (s.size() < n) return 0;
  for (std::size_t i = 1; i < n; ++i) {
    if (!IsContinuation(b(i))) return 0;
  }
  if (lead == 0xC2 && b(1) < 0xA0) return 0;  // C1 controls
  if (lead == 0xE0 && b(1) < 0xA0) return 0;  // overlong
  if (lead == 0xED && b(1) > 0x9F) return 0;  // surrogates
  if (lead == 0xF0 && b(1) < 0x90) return 0;  // overlong
  if (lead == 0xF4 && b(1) > 0x8F) return 0;  // above U+10FFFF
  return n;
}

}  // namespace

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

std::string EscapeForMessage(std::string_view text, std::size_t max_chars) {
  static const char kHex[] = "0123456789ABCDEF";
  std::string out;
  std::size_t keep = 0;  // the length of `out` at the last cut that leaves room for "..."
  std::size_t i = 0;
  while (i < text.size()) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    std::string piece;
    std::size_t used = 1;
    if (c == '"' || c == '\\') {
      piece = {'\\', static_cast<char>(c)};
    } else if (c >= 0x20 && c < 0x7F) {
      piece = std::string(1, static_cast<char>(c));
    } else if (const std::size_t n = c >= 0x80 ? Utf8SequenceLength(text.substr(i)) : 0; n > 0) {
      piece = std::string(text.substr(i, n));
      used = n;
    } else {
      piece = {'\\', 'x', kHex[c >> 4], kHex[c & 0xF]};
    }
    if (out.size() + piece.size() > max_chars) {
      out.resize(keep);
      return out + "...";
    }
    out += piece;
    i += used;
    if (out.size() + 3 <= max_chars) keep = out.size();
  }
  return out;
}

std::string QuoteForMessage(std::string_view text, std::size_t max_chars) {
  return "\"" + EscapeForMessage(text, max_chars > 2 ? max_chars - 2 : 0) + "\"";
}

std::string WroteLines(const std::vector<std::string>& files) {
  std::string out;
  for (const std::string& f : files) {
    if (!f.empty()) out += "wrote " + f + "\n";
  }
  return out;
}

std::string FormatClock(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const long s = std::lround(seconds);
  std::string out;
  Appendf(&out, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  return out;
}

bool IsPlainDecimal(std::string_view t) {
  std::size_t i = 0;
  const auto digits = [&] {
    const std::size_t from = i;
    while (i < t.size() && t[i] >= '0' && t[i] <= '9') ++i;
    return i - from;
  };
  if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
  std::size_t mantissa = digits();
  if (i < t.size() && t[i] == '.') {
    ++i;
    mantissa += digits();
  }
  if (mantissa == 0) return false;
  if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
    if (digits() == 0) return false;
  }
  return i == t.size();
}

std::string CheckNumberText(const std::string& text, const NumberRule& rule) {
  char* end = nullptr;
  const bool blank = text.empty() || std::isspace(static_cast<unsigned char>(text.front()));
  const long double value = blank ? 0 : std::strtold(text.c_str(), &end);
  if (blank || end == text.c_str() || *end != '\0') return "\"" + text + "\" is not a number";
  // strtold also takes hex, inf and nan: only a plain decimal is a finite value here.
  const bool decimal = IsPlainDecimal(text);
  const bool decimal_integer = decimal && text.find_first_of(".eE") == std::string::npos;
  if (rule.integer && rule.lo == 0 && decimal_integer && value < 0) return "must be a non-negative integer, got " + text;
  if (!decimal || (rule.integer && !decimal_integer) || value < rule.lo || value > rule.hi) {
    return "must be " + rule.expected + ", got " + text;
  }
  return {};
}

std::vector<double> ParseNumbers(const std::string& text, const std::string& what, int count,
                                 const std::string& expected) {
  std::istringstream in(text);
  std::vector<double> v;
  std::string tok;
  while (in >> tok) {
    double x = 0.0;
    try {
      size_t used = 0;
      x = std::stod(tok, &used);
      if (used != tok.size() || (std::isfinite(x) && !IsPlainDecimal(tok))) throw std::invalid_argument(tok);
    } catch (const std::exception&) {
      throw std::invalid_argument(what + ": \"" + tok + "\" is not a number (expected " + expected + ")");
    }
    if (!std::isfinite(x)) throw std::invalid_argument(what + ": values must be finite, got \"" + text + "\"");
    v.push_back(x);
  }
  if (static_cast<int>(v.size()) != count) {
    throw std::invalid_argument(what + " expects " + std::to_string(count) + " numbers " + expected + ", got \"" +
                                text + "\"");
  }
  return v;
}

}  // namespace graspkit
