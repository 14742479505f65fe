#pragma once
/// @file
/// The one strict-JSON engine of graspkit: every reader of a JSON file or field (camera, hand-eye,
/// grasps, model and training configurations) goes through it, so all of them reject the same
/// mistakes with the same words (Drake's yaml_io_options habit: an unknown key is an error).
///
/// Messages name the source and the key: `camera.json: key "fx" must be a number, got "abc"`,
/// `model config: unknown key "backbone_dpeth"`, `camera intrinsics: missing key "cy"`. A quoted
/// offending value is shortened by Summarize(), so a huge or deeply nested value never floods a
/// message (nor overflows the stack, as `dump()` of a 100k-deep array would).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "graspkit/core/error.h"

namespace graspkit::config {

/// The deepest nesting of arrays and objects that ParseJson accepts.
inline constexpr int kMaxJsonDepth = 200;

/// Parses JSON text strictly; `what` names the source in the error ("camera.json").
/// @throws DataError `<what>: invalid JSON at byte N near "<text there, escaped>"` on a syntax
///   error; `<what>: invalid JSON (<reason>)` for e.g. a number too large for a double;
///   `<what>: JSON nested deeper than 200 levels` (kMaxJsonDepth; checked while parsing, before
///   anything recurses over the value); `<what>: duplicate key "fx"` when an object holds a key
///   twice (nlohmann would keep the last).
nlohmann::json ParseJson(const std::string& text, const std::string& what);

/// ParseJson of a file's text, the path naming it in errors.
/// @throws DataError when the file cannot be read (ReadFileToString), or as ParseJson.
nlohmann::json ReadJsonFile(const std::filesystem::path& path);

/// A one-line rendering of `v` for error messages, at most about `max_chars` characters: its
/// `dump()` when short, else cut with "...". Arrays and objects below depth 3 show as `[...]` /
/// `{...}`; the work is bounded by `max_chars`, not by the size or depth of `v`.
std::string Summarize(const nlohmann::json& v, std::size_t max_chars = 80);

/// Typed values. `where` names the value ("camera.json: key \"fx\""); the message is
/// `<where> must be <kind>, got <Summarize(v)>`.
/// @throws DataError when `v` is not of the kind (or, for `AsInt`, out of `int`'s range).
double AsNumber(const nlohmann::json& v, const std::string& where);
int AsInt(const nlohmann::json& v, const std::string& where);
std::uint64_t AsUint64(const nlohmann::json& v, const std::string& where);
bool AsBool(const nlohmann::json& v, const std::string& where);
std::string AsString(const nlohmann::json& v, const std::string& where);
std::vector<double> AsNumberArray(const nlohmann::json& v, const std::string& where);

/// A string parsed by `parse(name)`, which throws std::invalid_argument naming the value
/// (ParsePyramidKind and the like). @throws DataError `<where>: <parse's message>`.
template <typename Parse>
auto AsEnum(const nlohmann::json& v, const std::string& where, Parse&& parse) -> decltype(parse(std::string())) {
  const std::string name = AsString(v, where);
  try {
    return parse(name);
  } catch (const std::invalid_argument& e) {
    throw DataError(where + ": " + e.what());
  }
}

/// Reads one JSON object strictly: it records which keys were read, and Finish() then rejects
/// the keys nobody read (unknown) and the required keys that were absent (missing). Absent
/// required keys are collected rather than thrown at once, so one message lists all of them.
///
/// @code
///   ObjectReader r(j, "camera intrinsics");
///   K.fx = r.Number("fx");
///   r.Read("width", K.width);
///   r.Finish();  // throws on unknown or missing keys
/// @endcode
///
/// `j` must outlive the reader.
class ObjectReader {
 public:
  enum Presence { kRequired, kOptional };

  /// @throws DataError `<what>: expected a JSON object, got <Summarize(j)>`.
  ObjectReader(const nlohmann::json& j, std::string what);

  const std::string& what() const { return what_; }
  /// `<what>: key "<key>"`, the prefix of a message about that key's value.
  std::string Where(const std::string& key) const;
  /// Whether `key` is present (does not count as reading it).
  bool Has(const std::string& key) const;

  /// The value at `key`, marked as read; nullptr when absent (recorded as missing if required).
  const nlohmann::json* Find(const std::string& key, Presence presence = kRequired);

  /// Typed reads: store the value at `key` into `out` and return true; when absent, leave `out`
  /// as it is and return false (recording a required key as missing).
  /// @throws DataError naming the key when the value has the wrong type.
  bool Read(const std::string& key, double& out, Presence presence = kRequired);
  bool Read(const std::string& key, int& out, Presence presence = kRequired);
  bool Read(const std::string& key, std::uint64_t& out, Presence presence = kRequired);
  bool Read(const std::string& key, bool& out, Presence presence = kRequired);
  bool Read(const std::string& key, std::string& out, Presence presence = kRequired);
  bool Read(const std::string& key, std::vector<double>& out, Presence presence = kRequired);

  /// A required number / integer; 0 when absent (Finish() then throws).
  double Number(const std::string& key);
  int Integer(const std::string& key);

  /// @throws DataError `<what>: unknown key "a"` and/or `missing key "c"` (plural "keys" for
  ///   several; both in one message, `; `-separated, as for a misspelt key: the typo is unknown,
  ///   the right one missing). At most 5 keys are named, then "and N more".
  void Finish() const;

 private:
  const nlohmann::json& j_;
  std::string what_;
  std::set<std::string> read_;
  std::vector<std::string> missing_;
};

}  // namespace graspkit::config
