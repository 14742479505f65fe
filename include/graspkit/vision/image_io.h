#pragma once
/// @file
/// Writing images the way every graspkit output is written: encoded by the file's extension,
/// then written through a temporary file and a rename (graspkit/core/file_io.h).

#include <filesystem>

#include <opencv2/core.hpp>

namespace graspkit {

/// Encodes `image` by the extension of `path` (.png, .tiff, .jpg) and writes it atomically.
/// @throws DataError naming the path when the image cannot be encoded in that format or written.
void WriteImageAtomic(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace graspkit
