#pragma once
/// @file
/// Writing images the way every graspkit output is written: encoded by the file's extension,
/// then written through a temporary file and a rename (graspkit/core/file_io.h).

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

namespace graspkit {

/// Checks up front that `path` names an image file WriteImageAtomic can write: the extension
/// is .png, .tiff, .tif, .jpg or .jpeg (any case), then CheckOutputFile (graspkit/core/file_io.h).
/// @throws std::invalid_argument naming `flag` (the option or field the path came from) and `path`;
///   DataError as CheckOutputFile.
void CheckImageOutput(const std::string& flag, const std::filesystem::path& path);

/// Encodes `image` by the extension of `path` (.png, .tiff, .jpg) and writes it atomically.
/// @throws DataError naming the path when the image cannot be encoded in that format or written.
void WriteImageAtomic(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace graspkit
