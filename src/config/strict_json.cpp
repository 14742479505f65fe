#include "graspkit/config/strict_json.h"

#include <algorithm>
#include <limits>
#include <utility>

#include <nlohmann/json.hpp>

#include "graspkit/core/file_io.h"
#include "graspkit/core/text.h"

namespace graspkit::config {
namespace {

constexpr int kSummaryDepth = 3;    // containers deeper than this show as [...] / {...}
constexpr std::size_t kMaxKeysNamed = 5;
constexpr std::size_t kMaxKeyChars = 60;
constexpr std::size_t kSnippetChars = 24;  // text quoted after "invalid JSON at byte N near"

bool IsUtf8Continuation(char c) { return (static_cast<unsigned char>(c) & 0xC0) == 0x80; }

// The first `n` bytes of `s`, shortened so that no UTF-8 sequence is cut in two.
std::string Utf8Prefix(const std::string& s, std::size_t n) {
  if (n >= s.size()) return s;
  while (n > 0 && IsUtf8Continuation(s[n])) --n;
  return s.substr(0, n);
}

void AppendString(const std::string& s, std::size_t budget, std::string& out) {
  // One byte over the budget is enough for the final cut to see that it was long.
  out += nlohmann::json(Utf8Prefix(s, budget + 1)).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

// dump(), but it stops once `out` passes `limit` and does not descend below kSummaryDepth, so
// its cost and its stack depth are bounded whatever `v` is.
void AppendSummary(const nlohmann::json& v, int depth, std::size_t limit, std::string& out) {
  const std::size_t budget = limit > out.size() ? limit - out.size() : 0;
  if (v.is_string()) {
    AppendString(v.get_ref<const std::string&>(), budget, out);
  } else if (v.is_array() || v.is_object()) {
    const bool array = v.is_array();
    if (v.empty()) {
      out += array ? "[]" : "{}";
      return;
    }
    if (depth >= kSummaryDepth) {
      out += array ? "[...]" : "{...}";
      return;
    }
    out += array ? '[' : '{';
    for (auto it = v.begin(); it != v.end() && out.size() <= limit; ++it) {
      if (it != v.begin()) out += ',';
      if (!array) {
        AppendString(it.key(), limit > out.size() ? limit - out.size() : 0, out);
        out += ':';
      }
      AppendSummary(it.value(), depth + 1, limit, out);
    }
    out += array ? ']' : '}';
  } else {
    out += v.dump();  // a number, a boolean, null: short
  }
}

// A key from the file, escaped (a JSON key may hold "\u001b") and shortened.
std::string QuoteKey(const std::string& key) { return QuoteForMessage(key, kMaxKeyChars + 5); }

std::string KeyList(const char* noun, const std::vector<std::string>& keys) {
  std::string s = std::string(noun) + (keys.size() > 1 ? " keys " : " key ");
  for (std::size_t i = 0; i < keys.size() && i < kMaxKeysNamed; ++i) s += (i ? ", " : "") + QuoteKey(keys[i]);
  if (keys.size() > kMaxKeysNamed) s += " and " + std::to_string(keys.size() - kMaxKeysNamed) + " more";
  return s;
}

}  // namespace

nlohmann::json ParseJson(const std::string& text, const std::string& what) {
  // The keys of each open container (arrays keep an empty set), so that a duplicated key is an
  // error rather than "the last one wins"; the stack's size is the nesting depth, checked before
  // anything recurses over the value (dump(), copies, comparisons).
  std::vector<std::set<std::string>> open;
  const auto check = [&](int /*depth*/, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    switch (event) {
      case Event::object_start:
      case Event::array_start:
        GRASPKIT_CHECK_DATA(open.size() < static_cast<std::size_t>(kMaxJsonDepth), what,
                            ": JSON nested deeper than ", kMaxJsonDepth, " levels");
        open.emplace_back();
        break;
      case Event::key: {
        const std::string& key = parsed.get_ref<const std::string&>();
        GRASPKIT_CHECK_DATA(!open.empty() && open.back().insert(key).second, what, ": duplicate key ",
                            QuoteKey(key));
        break;
      }
      case Event::object_end:
      case Event::array_end:
        if (!open.empty()) open.pop_back();
        break;
      case Event::value:
        break;
    }
    return true;
  };
  try {
    return nlohmann::json::parse(text, check);
  } catch (const nlohmann::json::parse_error& e) {
    std::string message = internal::Concat(what, ": invalid JSON at byte ", e.byte);
    const std::size_t at = e.byte > 0 ? e.byte - 1 : 0;
    if (at < text.size()) {
      message +=
          " near " + QuoteForMessage(std::string_view(text).substr(at, kSnippetChars), kSnippetChars + 5);
    }
    throw DataError(message);
  } catch (const nlohmann::json::exception& e) {  // e.g. a number too large for a double
    throw DataError(internal::Concat(what, ": invalid JSON (", EscapeForMessage(e.what(), 120), ")"));
  }
}

std::string Summarize(const nlohmann::json& v, std::size_t max_chars) {
  std::string out;
  AppendSummary(v, 0, max_chars, out);
  if (out.size() <= max_chars) return out;
  return Utf8Prefix(out, max_chars > 3 ? max_chars - 3 : 0) + "...";
}

double AsNumber(const nlohmann::json& v, const std::string& where) {
  GRASPKIT_CHECK_DATA(v.is_number(), where, " must be a number, got ", Summarize(v));
  return v.get<double>();
}

int AsInt(const nlohmann::json& v, const std::string& where) {
  GRASPKIT_CHECK_DATA(v.is_number_integer(), where, " must be an integer, got ", Summarize(v));
  // Range-check before narrowing: 2^32 + 640 must not wrap to 640, nor 2^64 - 1 to -1.
  const bool in_range = v.is_number_unsigned()
                            ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<int>::max())
                            : v.get<std::int64_t>() >= std::numeric_limits<int>::min() &&
                                  v.get<std::int64_t>() <= std::numeric_limits<int>::max();
  GRASPKIT_CHECK_DATA(in_range, where, " is out of range, got ", Summarize(v));
  return static_cast<int>(v.get<std::int64_t>());
}

std::uint64_t AsUint64(const nlohmann::json& v, const std::string& where) {
  GRASPKIT_CHECK_DATA(v.is_number_unsigned() || (v.is_number_integer() && v.get<std::int64_t>() >= 0), where,
                      " must be a non-negative integer, got ", Summarize(v));
  return v.get<std::uint64_t>();
}

bool AsBool(const nlohmann::json& v, const std::string& where) {
  GRASPKIT_CHECK_DATA(v.is_boolean(), where, " must be true or false, got ", Summarize(v));
  return v.get<bool>();
}

std::string AsString(const nlohmann::json& v, const std::string& where) {
  GRASPKIT_CHECK_DATA(v.is_string(), where, " must be a string, got ", Summarize(v));
  return v.get<std::string>();
}

std::vector<double> AsNumberArray(const nlohmann::json& v, const std::string& where) {
  GRASPKIT_CHECK_DATA(v.is_array(), where, " must be an array of numbers, got ", Summarize(v));
  std::vector<double> out;
  out.reserve(v.size());
  for (const auto& e : v) {
    GRASPKIT_CHECK_DATA(e.is_number(), where, " must be an array of numbers, got ", Summarize(v));
    out.push_back(e.get<double>());
  }
  return out;
}

ObjectReader::ObjectReader(const nlohmann::json& j, std::string what) : j_(j), what_(std::move(what)) {
  GRASPKIT_CHECK_DATA(j_.is_object(), what_, ": expected a JSON object, got ", Summarize(j_));
}

std::string ObjectReader::Where(const std::string& key) const { return what_ + ": key " + QuoteKey(key); }

bool ObjectReader::Has(const std::string& key) const { return j_.contains(key); }

const nlohmann::json* ObjectReader::Find(const std::string& key, Presence presence) {
  read_.insert(key);
  const auto it = j_.find(key);
  if (it != j_.end()) return &*it;
  if (presence == kRequired && std::find(missing_.begin(), missing_.end(), key) == missing_.end()) {
    missing_.push_back(key);
  }
  return nullptr;
}

bool ObjectReader::Read(const std::string& key, double& out, Presence presence) {
  const nlohmann::json* v = Find(key, presence);
  if (v != nullptr) out = AsNumber(*v, Where(key));
  return v != nullptr;
}

bool ObjectReader::Read(const std::string& key, int& out, Presence presence) {
  const nlohmann::json* v = Find(key, presence);
  if (v != nullptr) out = AsInt(*v, Where(key));
  return v != nullptr;
}

bool ObjectReader::Read(const std::string& key, std::uint64_t& out, Presence presence) {
  const nlohmann::json* v = Find(key, presence);
  if (v != nullptr) out = AsUint64(*v, Where(key));
  return v != nullptr;
}

bool ObjectReader::Read(const std::string& key, bool& out, Presence presence) {
  const nlohmann::json* v = Find(key, presence);
  if (v != nullptr) out = AsBool(*v, Where(key));
  return v != nullptr;
}

bool ObjectReader::Read(const std::string& key, std::string& out, Presence presence) {
  const nlohmann::json* v = Find(key, presence);
  if (v != nullptr) out = AsString(*v, Where(key));
  return v != nullptr;
}

bool ObjectReader::Read(const std::string& key, std::vector<double>& out, Presence presence) {
  const nlohmann::json* v = Find(key, presence);
  if (v != nullptr) out = AsNumberArray(*v, Where(key));
  return v != nullptr;
}

double ObjectReader::Number(const std::string& key) {
  double v = 0;
  Read(key, v);
  return v;
}

int ObjectReader::Integer(const std::string& key) {
  int v = 0;
  Read(key, v);
  return v;
}

void ObjectReader::Finish() const {
  std::vector<std::string> unknown;
  for (const auto& item : j_.items()) {
    if (read_.count(item.key()) == 0) unknown.push_back(item.key());
  }
  if (unknown.empty() && missing_.empty()) return;
  std::string message = what_ + ": ";
  if (!unknown.empty()) message += KeyList("unknown", unknown);
  if (!unknown.empty() && !missing_.empty()) message += "; ";
  if (!missing_.empty()) message += KeyList("missing", missing_);
  throw DataError(message);
}

nlohmann::json ReadJsonFile(const std::filesystem::path& path) { return ParseJson(ReadFileToString(path), path.string()); }

}  // namespace graspkit::config
