#pragma once
// The message of the exception a piece of code throws, for tests that check error text.
#include <gtest/gtest.h>

#include <exception>
#include <string>

namespace graspkit::test {

/// `what()` of the E that `f` throws; fails the test (and returns "") when `f` throws nothing.
/// Another exception type passes through, and fails the test as uncaught.
template <typename E = std::exception, typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an exception";
  return "";
}

}  // namespace graspkit::test
