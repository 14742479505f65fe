#include "graspkit/config/strict_json.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "graspkit/core/error.h"

namespace graspkit::config {
namespace {

template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const DataError& e) {
    return e.what();
  }
  return "";
}

int ParseColour(const std::string& name) {
  if (name == "red") return 1;
  throw std::invalid_argument("colour: expected \"red\", got \"" + name + "\"");
}

TEST(StrictJson, ReadsTypedFields) {
  const nlohmann::json j = {{"n", 1.5}, {"i", -3}, {"u", 12345678901234ull}, {"b", true},
                            {"s", "x"}, {"v", {1, 2.5}}, {"c", "red"}};
  ObjectReader r(j, "t.json");
  double n = 0;
  int i = 0;
  std::uint64_t u = 0;
  bool b = false;
  std::string s;
  std::vector<double> v;
  EXPECT_TRUE(r.Read("n", n));
  EXPECT_TRUE(r.Read("i", i));
  EXPECT_TRUE(r.Read("u", u));
  EXPECT_TRUE(r.Read("b", b));
  EXPECT_TRUE(r.Read("s", s));
  EXPECT_TRUE(r.Read("v", v));
  EXPECT_EQ(AsEnum(*r.Find("c"), r.Where("c"), ParseColour), 1);
  double absent = 7;
  EXPECT_FALSE(r.Read("absent", absent, ObjectReader::kOptional));
  EXPECT_EQ(absent, 7);  // untouched
  EXPECT_NO_THROW(r.Finish());
  EXPECT_EQ(n, 1.5);
  EXPECT_EQ(i, -3);
  EXPECT_EQ(u, 12345678901234ull);
  EXPECT_TRUE(b);
  EXPECT_EQ(s, "x");
  EXPECT_EQ(v, (std::vector<double>{1, 2.5}));
}

TEST(StrictJson, UnknownKeyIsNamed) {
  const nlohmann::json j = {{"fx", 1}, {"fxx", 2}};
  ObjectReader r(j, "camera.json");
  r.Number("fx");
  EXPECT_EQ(ErrorOf([&] { r.Finish(); }), "camera.json: unknown key \"fxx\"");
  // Has() does not count as reading.
  ObjectReader r2(j, "camera.json");
  EXPECT_TRUE(r2.Has("fx"));
  EXPECT_EQ(ErrorOf([&] { r2.Finish(); }), "camera.json: unknown keys \"fx\", \"fxx\"");
}

TEST(StrictJson, MissingKeysAreCollected) {
  const nlohmann::json j = {{"fy", 1}};
  ObjectReader r(j, "camera.json");
  EXPECT_EQ(r.Number("fx"), 0);  // absent: a placeholder, reported by Finish
  r.Number("fy");
  r.Integer("width");
  EXPECT_EQ(r.Find("cy", ObjectReader::kOptional), nullptr);  // optional: not missing
  EXPECT_EQ(ErrorOf([&] { r.Finish(); }), "camera.json: missing keys \"fx\", \"width\"");
}

TEST(StrictJson, MisspeltKeyIsUnknownAndMissingInOneLine) {
  const nlohmann::json j = {{"theta", 0}};
  ObjectReader r(j, "grasp");
  r.Number("theta_deg");
  EXPECT_EQ(ErrorOf([&] { r.Finish(); }), "grasp: unknown key \"theta\"; missing key \"theta_deg\"");
}

TEST(StrictJson, ManyUnknownKeysAreCounted) {
  nlohmann::json j = nlohmann::json::object();
  for (int k = 0; k < 1000; ++k) j["k" + std::to_string(1000 + k)] = k;
  ObjectReader r(j, "t");
  const std::string e = ErrorOf([&] { r.Finish(); });
  EXPECT_EQ(e, "t: unknown keys \"k1000\", \"k1001\", \"k1002\", \"k1003\", \"k1004\" and 995 more");
}

TEST(StrictJson, WrongTypeNamesKeyAndValue) {
  const nlohmann::json j = {{"fx", "abc"}, {"w", 640.5}, {"big", 4294967936LL}, {"max", 18446744073709551615ull},
                            {"seed", -1}, {"b", 1}, {"s", 2}, {"v", {1, "x"}}, {"c", "blue"}};
  ObjectReader r(j, "camera.json");
  double d;
  int i;
  std::uint64_t u;
  bool b;
  std::string s;
  std::vector<double> v;
  EXPECT_EQ(ErrorOf([&] { r.Read("fx", d); }), "camera.json: key \"fx\" must be a number, got \"abc\"");
  EXPECT_EQ(ErrorOf([&] { r.Read("w", i); }), "camera.json: key \"w\" must be an integer, got 640.5");
  // 2^32 + 640 must not wrap to 640, nor 2^64 − 1 to −1.
  EXPECT_EQ(ErrorOf([&] { r.Read("big", i); }), "camera.json: key \"big\" is out of range, got 4294967936");
  EXPECT_NE(ErrorOf([&] { r.Read("max", i); }).find("is out of range"), std::string::npos);
  EXPECT_EQ(ErrorOf([&] { r.Read("seed", u); }), "camera.json: key \"seed\" must be a non-negative integer, got -1");
  EXPECT_EQ(ErrorOf([&] { r.Read("b", b); }), "camera.json: key \"b\" must be true or false, got 1");
  EXPECT_EQ(ErrorOf([&] { r.Read("s", s); }), "camera.json: key \"s\" must be a string, got 2");
  EXPECT_EQ(ErrorOf([&] { r.Read("v", v); }), "camera.json: key \"v\" must be an array of numbers, got [1,\"x\"]");
  EXPECT_EQ(ErrorOf([&] { AsEnum(j.at("c"), r.Where("c"), ParseColour); }),
            "camera.json: key \"c\": colour: expected \"red\", got \"blue\"");
  EXPECT_EQ(ErrorOf([] { ObjectReader(nlohmann::json::array({1, 2}), "m.json"); }),
            "m.json: expected a JSON object, got [1,2]");
}

TEST(StrictJson, SummaryOfShortValuesIsTheirDump) {
  for (const nlohmann::json& v : {nlohmann::json(1), nlohmann::json(-2.5), nlohmann::json(true), nlohmann::json(),
                                  nlohmann::json("abc"), nlohmann::json::array(), nlohmann::json::object(),
                                  nlohmann::json{{"a", {1, 2}}, {"b", "x"}}, nlohmann::json{{1, 0}, {0, 1}}}) {
    EXPECT_EQ(Summarize(v), v.dump());
  }
}

TEST(StrictJson, SummaryShortensLongValues) {
  const std::string s = Summarize(std::string(100000, 'a'));
  EXPECT_EQ(s.size(), 80u);
  EXPECT_EQ(s, "\"" + std::string(76, 'a') + "...");
  nlohmann::json big = nlohmann::json::array();
  for (int k = 0; k < 100000; ++k) big.push_back(k);
  const std::string b = Summarize(big);
  EXPECT_EQ(b.size(), 80u);
  EXPECT_EQ(b.substr(0, 8), "[0,1,2,3");
  EXPECT_EQ(b.substr(77), "...");
  EXPECT_EQ(Summarize(big, 10), "[0,1,2,...");
  // A long key inside an object is cut too.
  EXPECT_EQ(Summarize({{std::string(1000, 'k'), 1}}).size(), 80u);
  // No UTF-8 sequence is cut in two: "é" is 2 bytes.
  std::string accents;
  for (int k = 0; k < 100; ++k) accents += "\xc3\xa9";
  const std::string u = Summarize(accents, 10);
  EXPECT_EQ(u, "\"\xc3\xa9\xc3\xa9\xc3\xa9...");
}

TEST(StrictJson, SummaryOfDeepValuesIsBounded) {
  EXPECT_EQ(Summarize(nlohmann::json::parse("[[[[1]]]]")), "[[[[...]]]]");
  EXPECT_EQ(Summarize(nlohmann::json::parse("{\"a\":{\"b\":{\"c\":{\"d\":1}}}}")), "{\"a\":{\"b\":{\"c\":{...}}}}");
  // dump() of this would recurse 100k deep; the summary stops at depth 3.
  const std::string text = std::string(100000, '[') + std::string(100000, ']');
  nlohmann::json deep = ParseJson(text, "deep.json");
  EXPECT_EQ(Summarize(deep), "[[[[...]]]]");
  nlohmann::json j = nlohmann::json::object();
  j["fx"] = std::move(deep);  // moved: a copy would recurse too
  ObjectReader r(j, "camera.json");
  EXPECT_EQ(ErrorOf([&] { r.Number("fx"); }), "camera.json: key \"fx\" must be a number, got [[[[...]]]]");
}

TEST(StrictJson, ParseJsonNamesTheSource) {
  EXPECT_EQ(ParseJson("{\"a\": 1}", "x.json").at("a"), 1);
  EXPECT_NE(ErrorOf([] { ParseJson("{\"a\": ", "cam.json"); }).find("cam.json: invalid JSON at byte "), std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseJson("{\"a\": 1e400}", "cam.json"); }).find("cam.json: invalid JSON"), std::string::npos);
}

}  // namespace
}  // namespace graspkit::config
