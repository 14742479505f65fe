#pragma once
// The strict-JSON engine shared by the configuration structs (model_config.cpp for ModelConfig,
// train_config.cpp for AugmentConfig and TrainConfig): every struct lists its fields once, in
// VisitFields (and its optional keys, with the value their absence means, in
// VisitOptionalFields); reading, writing and comparing are written once over that list, here.
// Each struct's visitors are defined in its own .cpp, the one place they are instantiated.
// Private to src/nets.

#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "graspkit/config/strict_json.h"
#include "graspkit/core/error.h"
#include "graspkit/nets/model_config.h"
#include "graspkit/nets/train_config.h"

namespace graspkit::nets::config_fields {

template <typename V>
void VisitFields(ModelConfig& c, V&& v);
template <typename V>
void VisitFields(AugmentConfig& c, V&& v);
template <typename V>
void VisitFields(TrainConfig& c, V&& v);
// Optional keys: absent means the value given here (not the struct's default).
template <typename V>
void VisitOptionalFields(ModelConfig& c, V&& v);
template <typename V>
void VisitOptionalFields(AugmentConfig& c, V&& v);
template <typename V>
void VisitOptionalFields(TrainConfig& c, V&& v);

// --- values <-> JSON ---
inline nlohmann::json ValueToJson(int v) { return v; }
inline nlohmann::json ValueToJson(std::uint64_t v) { return v; }
inline nlohmann::json ValueToJson(double v) { return v; }
inline nlohmann::json ValueToJson(bool v) { return v; }
inline nlohmann::json ValueToJson(const std::string& v) { return v; }
inline nlohmann::json ValueToJson(const std::vector<double>& v) { return v; }
inline nlohmann::json ValueToJson(PyramidKind v) { return ToString(v); }
inline nlohmann::json ValueToJson(LrSchedule v) { return ToString(v); }
inline nlohmann::json ValueToJson(const AugmentConfig& v) { return ToJson(v); }

// Reads one field through the strict-JSON engine; an absent key leaves the default for
// Finish() to report.
template <typename T>
inline void ReadField(config::ObjectReader& r, const char* key, T& v) {
  r.Read(key, v);
}
inline void ReadField(config::ObjectReader& r, const char* key, PyramidKind& v) {
  if (const nlohmann::json* j = r.Find(key)) v = config::AsEnum(*j, r.Where(key), ParsePyramidKind);
}
inline void ReadField(config::ObjectReader& r, const char* key, LrSchedule& v) {
  if (const nlohmann::json* j = r.Find(key)) v = config::AsEnum(*j, r.Where(key), ParseLrSchedule);
}
inline void ReadField(config::ObjectReader& r, const char* key, AugmentConfig& v) {
  if (const nlohmann::json* j = r.Find(key)) v = AugmentConfigFromJson(*j, r.Where(key));
}

template <typename T>
nlohmann::json StructToJson(const T& c) {
  nlohmann::json j = nlohmann::json::object();
  T copy = c;
  VisitFields(copy, [&](const char* key, auto& value) { j[key] = ValueToJson(value); });
  VisitOptionalFields(copy, [&](const char* key, auto& value, auto) { j[key] = ValueToJson(value); });
  return j;
}

// Keys of levers removed after measurement (docs/experiments/not-kept.md). A file written before
// keeps loading while such a key holds the value that meant "off"; any other value is refused,
// naming the key, since the model would no longer run as it was measured.
struct RetiredKey {
  const char* key;
  const char* lever;
  nlohmann::json off;
};
template <typename T>
std::vector<RetiredKey> RetiredKeys() {
  return {};
}
// ModelConfig's retired keys (model_config.cpp).
template <>
std::vector<RetiredKey> RetiredKeys<ModelConfig>();

template <typename T>
void ReadRetiredKeys(config::ObjectReader& r) {
  for (const RetiredKey& k : RetiredKeys<T>()) {
    const nlohmann::json* j = r.Find(k.key, config::ObjectReader::kOptional);
    if (j != nullptr && *j != k.off) {
      throw DataError(r.Where(k.key) + " is " + config::Summarize(*j) + ", but " + k.lever +
                      " was removed (docs/experiments/not-kept.md); only " + k.off.dump() + " (off) still loads");
    }
  }
}

template <typename T>
T StructFromJson(const nlohmann::json& j, const std::string& what) {
  config::ObjectReader r(j, what);
  T c;
  ReadRetiredKeys<T>(r);
  VisitFields(c, [&](const char* key, auto& value) { ReadField(r, key, value); });
  VisitOptionalFields(c, [&](const char* key, auto& value, auto absent) {
    value = absent;
    r.Read(key, value, config::ObjectReader::kOptional);
  });
  r.Finish();
  try {
    c.Validate();
  } catch (const std::invalid_argument& e) {
    throw DataError(what + ": " + e.what());
  }
  return c;
}

template <typename T>
void EraseAbsentDefaults(nlohmann::json& j) {
  if (!j.is_object()) return;
  T c;
  VisitOptionalFields(c, [&](const char* key, auto&, auto absent) {
    if (j.contains(key) && j.at(key) == ValueToJson(absent)) j.erase(key);
  });
  for (const RetiredKey& k : RetiredKeys<T>()) {
    if (j.contains(k.key) && j.at(k.key) == k.off) j.erase(k.key);
  }
}

inline std::string Join(const std::vector<double>& v) {
  std::ostringstream os;
  os << "[";
  for (size_t i = 0; i < v.size(); ++i) os << (i ? ", " : "") << v[i];
  os << "]";
  return os.str();
}

inline void CheckPositiveList(const std::vector<double>& v, size_t size, const char* name) {
  if (size > 0) {
    GRASPKIT_CHECK_ARG(v.size() == size, name, ": expected ", size, " values, got ", v.size(), " (", Join(v), ")");
  }
  GRASPKIT_CHECK_ARG(!v.empty(), name, ": expected at least one value");
  for (double x : v) GRASPKIT_CHECK_ARG(std::isfinite(x) && x > 0, name, ": expected values > 0, got ", Join(v));
}

inline void CheckFraction(double v, const char* name) {
  GRASPKIT_CHECK_ARG(v >= 0 && v <= 1, name, ": expected a value in [0, 1], got ", v);
}

}  // namespace graspkit::nets::config_fields
