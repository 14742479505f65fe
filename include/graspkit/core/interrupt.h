#pragma once
/// @file
/// Ctrl-C as a request to stop cleanly: long jobs (training, k-fold runs) poll it at safe points
/// and checkpoint before they return.

namespace graspkit {

/// While alive, SIGINT (Ctrl-C) only raises a flag that `raised()` reports; a second Ctrl-C ends
/// the process at once (SA_RESETHAND). The previous disposition comes back at destruction.
/// Process-wide: at most one alive at a time.
class ScopedInterruptFlag {
 public:
  ScopedInterruptFlag();
  ~ScopedInterruptFlag();
  ScopedInterruptFlag(const ScopedInterruptFlag&) = delete;
  ScopedInterruptFlag& operator=(const ScopedInterruptFlag&) = delete;

  /// Whether Ctrl-C came since construction.
  bool raised() const;
};

}  // namespace graspkit
