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
/// called with a fresh temporary path beside `path` and must create that file; on success it is
/// renamed onto `path`, and on any exception it is removed and the exception passes on (a
/// DataError naming `path` when the rename fails).
void WriteFileAtomic(const std::filesystem::path& path,
                     const std::function<void(const std::filesystem::path& tmp)>& write);

}  // namespace graspkit
