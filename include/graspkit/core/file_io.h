#pragma once
/// @file
/// Reading a whole file and writing one atomically, with errors that name it. std + POSIX only.

#include <filesystem>
#include <functional>
#include <string>

namespace graspkit {

/// The bytes of a regular file.
/// @throws DataError when the file is missing, not a regular file, or a read fails part way.
std::string ReadFileToString(const std::filesystem::path& path);

/// Writes `bytes` to `path` through a temporary file in the same folder, fsync and a rename, so
/// that a failure never leaves half a file nor destroys the old one. The folder must exist.
/// @throws DataError naming `path` when the temporary file cannot be written or renamed.
void WriteFileAtomic(const std::filesystem::path& path, const std::string& bytes);

/// The same for writers that need a path of their own (a LibTorch archive, say): `write` is
/// called with a fresh temporary path beside `path`, `NAME.tmp-<pid>-<random>`, and must create
/// that file; on success it is
/// renamed onto `path`, and on any exception it is removed and the exception passes on (a
/// DataError naming `path` when the rename fails).
void WriteFileAtomic(const std::filesystem::path& path,
                     const std::function<void(const std::filesystem::path& tmp)>& write);

/// Deletes the temporary files that WriteFileAtomic left beside `path` in a process that was
/// killed mid-write: the siblings `NAME.tmp-<pid>-*` whose process no longer exists, and those of
/// the older `NAME.tmp-<random>` form last modified over 10 minutes ago. A live writer's file is
/// kept. One scan of the parent folder; never throws (a file it cannot remove stays).
/// @return the number of files removed.
int RemoveStaleTemporaries(const std::filesystem::path& path);

/// Checks up front that a user-named output file can go where it is named: its folder exists
/// (it is not created: a misspelt folder should not silently become a new one) and the path is
/// not a folder. The one rule for every file graspkit writes where a user says.
/// @throws DataError "cannot write X: folder D does not exist" (or "is not a folder", "it is a folder").
void CheckOutputFile(const std::filesystem::path& path);

/// CheckOutputFile, and the folder the file goes into (the current one for a bare name) is
/// writable: for an output written only after a long run (a training checkpoint).
/// @throws DataError as CheckOutputFile, or "cannot write X: the folder D is not writable (REASON)".
void CheckWritableOutputFile(const std::filesystem::path& path);

/// A folder-valued output (a folder of frames, plots, fold results): created with its parents
/// when absent. @throws DataError naming `what` (the option or field) when it is, or lies under,
/// something that is not a folder, or cannot be created.
void PrepareOutputFolder(const std::string& what, const std::filesystem::path& dir);

}  // namespace graspkit
