#pragma once
/// @file
/// The heap policy for a process that runs one heavy job (training, detection, evaluation).

namespace graspkit {

/// Tells glibc's allocator to keep the memory it has allocated: no trimming of the heap top, no
/// mmap'ed blocks, the heap grown 256 MB at a time. glibc otherwise hands large freed blocks
/// back to the kernel, so every training step and detection faults its activations in again,
/// page by page: 25 % of a training step's samples were kernel page faults (perf). Measured on
/// `graspkit train` (1 epoch, 100 frames, 2 threads): wall 27.7 → 22.2 s, system time 5.8 → 2.9 s,
/// minor faults 748k → 260k, peak memory +4 %; a fold of `eval --folds` went from 1.9 to 1.0 s
/// per step (docs/detector.md). Process-wide: call it once, at the start of a program that runs
/// such a job (the graspkit CLI does). Does nothing when $GLIBC_TUNABLES names glibc.malloc
/// (the user's own setting wins) or without glibc.
void KeepFreedMemory();

}  // namespace graspkit
