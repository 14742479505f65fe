#pragma once
/// @file
/// The two kinds of failure a caller can cause (STYLE.md habit 4).
///
/// - `std::invalid_argument`: the caller passed a bad value (a negative width, a 3-element
///   pose, a NaN depth where one is required). The command line maps it to exit code 2.
/// - `graspkit::DataError`: the contents of a file or a data set are unusable (a missing
///   file, a malformed label line, an image of the wrong size). Exit code 1.
///
/// Both carry one line that names the bad value ("expected X, got Y").
/// Internal invariants are `assert`s, checked in debug builds only.

#include <sstream>
#include <stdexcept>
#include <string>

namespace graspkit {

/// A file or data set whose contents cannot be used.
class DataError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace internal {
template <typename... Args>
std::string Concat(const Args&... args) {
  std::ostringstream os;
  (os << ... << args);
  return os.str();
}
}  // namespace internal

/// `message` on one line: line breaks and tabs become single spaces (exception texts from OpenCV
/// and LibTorch end in newlines).
inline std::string OneLine(const std::string& message) {
  std::string out;
  bool space = false;
  for (const char c : message) {
    if (c == '\n' || c == '\r' || c == '\t') {
      space = !out.empty();
      continue;
    }
    if (space) out += ' ';
    space = false;
    out += c;
  }
  return out;
}

}  // namespace graspkit

/// Throws std::invalid_argument with the streamed message when `cond` is false.
#define GRASPKIT_CHECK_ARG(cond, ...)                                        \
  do {                                                                       \
    if (!(cond)) throw std::invalid_argument(::graspkit::internal::Concat(__VA_ARGS__)); \
  } while (false)

/// Throws graspkit::DataError with the streamed message when `cond` is false.
#define GRASPKIT_CHECK_DATA(cond, ...)                                       \
  do {                                                                       \
    if (!(cond)) throw ::graspkit::DataError(::graspkit::internal::Concat(__VA_ARGS__)); \
  } while (false)
