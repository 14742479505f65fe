#pragma once
/// @file
/// Building text reports (the libraries' Format*Report functions) and quoting file text in error
/// messages. std only.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace graspkit {

/// printf-style formatting appended to `out`, of any length.
void Appendf(std::string* out, const char* format, ...) __attribute__((format(printf, 2, 3)));

/// `text` made safe to print inside a one-line message, at most about `max_chars` characters:
/// control bytes, DEL, C1 controls and bytes that are not valid UTF-8 become `\xNN`; `"` and `\`
/// are escaped; printable ASCII and valid printable UTF-8 are kept. When the result would be
/// longer than `max_chars` it is cut (never inside an escape or a UTF-8 sequence) and ends in
/// "...". The work is bounded by `max_chars`, not by the size of `text`.
std::string EscapeForMessage(std::string_view text, std::size_t max_chars = 80);

/// EscapeForMessage() in double quotes: `"abc\x1b[31m..."`. For file text (a label line, a JSON
/// key or token) quoted in an error, so that no escape code or binary byte reaches the terminal.
std::string QuoteForMessage(std::string_view text, std::size_t max_chars = 80);

/// "wrote FILE\n" for each file that is not empty, in order: the last lines of a report that
/// wrote files.
std::string WroteLines(const std::vector<std::string>& files);

/// A duration as h:mm:ss ("--:--" when negative or not finite), for progress lines.
std::string FormatClock(double seconds);

/// Whether `text` is a plain decimal number, all of it: optional sign, digits with an optional
/// '.', an optional exponent. Not hex, inf, nan or trailing text (which strtod would take): the
/// one rule for numbers in label files and on the command line.
bool IsPlainDecimal(std::string_view text);

/// What a number written as text must be (a command-line value, say): in [lo, hi], and with
/// `integer` a decimal integer (no fraction, exponent or hex).
struct NumberRule {
  long double lo = 0, hi = 0;
  bool integer = false;
  std::string expected;  ///< The rule in words, for the message: "an integer in [1, 256]".
};

/// Empty when `text` is a plain decimal number (IsPlainDecimal) that keeps `rule`, else why not:
/// `"abc" is not a number` (also for blank text or leading white space), `must be a non-negative
/// integer, got -1` (an integer rule from 0), or `must be <expected>, got <text>`. A value that is
/// not a number is reported as such before any range.
std::string CheckNumberText(const std::string& text, const NumberRule& rule);

/// Exactly `count` finite plain-decimal numbers separated by white space, as in "x y z r p y".
/// `what` names the text in the error (an option: "--pose") and `expected` describes the numbers
/// ("\"x y z roll pitch yaw\"").
/// @throws std::invalid_argument `<what>: "tok" is not a number (expected <expected>)`, `<what>:
///   values must be finite, got "<text>"` or `<what> expects N numbers <expected>, got "<text>"`.
std::vector<double> ParseNumbers(const std::string& text, const std::string& what, int count,
                                 const std::string& expected);

}  // namespace graspkit
