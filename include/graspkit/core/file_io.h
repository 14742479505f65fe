#pragma once
/// @file
/// Reading a whole file, with errors that name it. std only.

#include <filesystem>
#include <string>

namespace graspkit {

/// The bytes of a regular file.
/// @throws DataError when the file is missing, not a regular file, or a read fails part way.
std::string ReadFileToString(const std::filesystem::path& path);

}  // namespace graspkit
