#include "graspkit/config/strict_json.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "graspkit/core/error.h"
#include "graspkit/core/text.h"
#include "error_of.h"

namespace graspkit::config {
namespace {

using test::ErrorOf;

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

TEST(StrictJson, ReadsAFileNamingItInErrors) {
  const std::filesystem::path file = std::filesystem::temp_directory_path() /
                                     ("graspkit-strict-json-" + std::to_string(::getpid()) + ".json");
  std::ofstream(file) << "{\"a\": 1}";
  EXPECT_EQ(ReadJsonFile(file)["a"], 1);
  std::ofstream(file) << "{\"a\": ";
  EXPECT_EQ(ErrorOf<DataError>([&] { ReadJsonFile(file); }).rfind(file.string() + ": invalid JSON", 0), 0u);
  std::filesystem::remove(file);
  EXPECT_THROW(ReadJsonFile(file), DataError);
}

TEST(StrictJson, UnknownKeyIsNamed) {
  const nlohmann::json j = {{"fx", 1}, {"fxx", 2}};
  ObjectReader r(j, "camera.json");
  r.Number("fx");
  EXPECT_EQ(ErrorOf<DataError>([&] { r.Finish(); }), "camera.json: unknown key \"fxx\"");
  // Has() does not count as reading.
  ObjectReader r2(j, "camera.json");
  EXPECT_TRUE(r2.Has("fx"));
  EXPECT_EQ(ErrorOf<DataError>([&] { r2.Finish(); }), "camera.json: unknown keys \"fx\", \"fxx\"");
}

TEST(StrictJson, MissingKeysAreCollected) {
  const nlohmann::json j = {{"fy", 1}};
  ObjectReader r(j, "camera.json");
  EXPECT_EQ(r.Number("fx"), 0);  // absent: a placeholder, reported by Finish
  r.Number("fy");
  r.Integer("width");
  EXPECT_EQ(r.Find("cy", ObjectReader::kOptional), nullptr);  // optional: not missing
  EXPECT_EQ(ErrorOf<DataError>([&] { r.Finish(); }), "camera.json: missing keys \"fx\", \"width\"");
}

TEST(StrictJson, MisspeltKeyIsUnknownAndMissingInOneLine) {
  const nlohmann::json j = {{"theta", 0}};
  ObjectReader r(j, "grasp");
  r.Number("theta_deg");
  EXPECT_EQ(ErrorOf<DataError>([&] { r.Finish(); }), "grasp: unknown key \"theta\"; missing key \"theta_deg\"");
}

TEST(StrictJson, ManyUnknownKeysAreCounted) {
  nlohmann::json j = nlohmann::json::object();
  for (int k = 0; k < 1000; ++k) j["k" + std::to_string(1000 + k)] = k;
  ObjectReader r(j, "t");
  const std::string e = ErrorOf<DataError>([&] { r.Finish(); });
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
  EXPECT_EQ(ErrorOf<DataError>([&] { r.Read("fx", d); }), "camera.json: key \"fx\" must be a number, got \"abc\"");
  EXPECT_EQ(ErrorOf<DataError>([&] { r.Read("w", i); }), "camera.json: key \"w\" must be an integer, got 640.5");
  // 2^32 + 640 must not wrap to 640, nor 2^64 − 1 to −1.
  EXPECT_EQ(ErrorOf<DataError>([&] { r.Read("big", i); }), "camera.json: key \"big\" is out of range, got 4294967936");
  EXPECT_NE(ErrorOf<DataError>([&] { r.Read("max", i); }).find("is out of range"), std::string::npos);
  EXPECT_EQ(ErrorOf<DataError>([&] { r.Read("seed", u); }), "camera.json: key \"seed\" must be a non-negative integer, got -1");
  EXPECT_EQ(ErrorOf<DataError>([&] { r.Read("b", b); }), "camera.json: key \"b\" must be true or false, got 1");
  EXPECT_EQ(ErrorOf<DataError>([&] { r.Read("s", s); }), "camera.json: key \"s\" must be a string, got 2");
  EXPECT_EQ(ErrorOf<DataError>([&] { r.Read("v", v); }), "camera.json: key \"v\" must be an array of numbers, got [1,\"x\"]");
  EXPECT_EQ(ErrorOf<DataError>([&] { AsEnum(j.at("c"), r.Where("c"), ParseColour); }),
            "camera.json: key \"c\": colour: expected \"red\", got \"blue\"");
  EXPECT_EQ(ErrorOf<DataError>([] { ObjectReader(nlohmann::json::array({1, 2}), "m.json"); }),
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
  // dump() of this would recurse 100k deep; the summary stops at depth 3. (ParseJson refuses
  // such a value; nlohmann's own parser, which does not recurse, builds it.)
  const std::string text = std::string(100000, '[') + std::string(100000, ']');
  nlohmann::json deep = nlohmann::json::parse(text);
  EXPECT_EQ(Summarize(deep), "[[[[...]]]]");
  nlohmann::json j = nlohmann::json::object();
  j["fx"] = std::move(deep);  // moved: a copy would recurse too
  ObjectReader r(j, "camera.json");
  EXPECT_EQ(ErrorOf<DataError>([&] { r.Number("fx"); }), "camera.json: key \"fx\" must be a number, got [[[[...]]]]");
}

TEST(StrictJson, ParseJsonNamesTheSource) {
  EXPECT_EQ(ParseJson("{\"a\": 1}", "x.json").at("a"), 1);
  EXPECT_NE(ErrorOf<DataError>([] { ParseJson("{\"a\": ", "cam.json"); }).find("cam.json: invalid JSON at byte "), std::string::npos);
  EXPECT_NE(ErrorOf<DataError>([] { ParseJson("{\"a\": 1e400}", "cam.json"); }).find("cam.json: invalid JSON"), std::string::npos);
}

TEST(StrictJson, ParseJsonRejectsDeepNestingBeforeRecursing) {
  const auto nested = [](int depth, const std::string& open, const std::string& close) {
    std::string s;
    for (int k = 0; k < depth; ++k) s += open;
    s += "1";
    for (int k = 0; k < depth; ++k) s += close;
    return s;
  };
  EXPECT_NO_THROW(ParseJson(nested(kMaxJsonDepth, "[", "]"), "ok.json"));
  EXPECT_NO_THROW(ParseJson(nested(kMaxJsonDepth, "{\"a\":", "}"), "ok.json"));
  EXPECT_EQ(ErrorOf<DataError>([&] { ParseJson(nested(kMaxJsonDepth + 1, "[", "]"), "deep.json"); }),
            "deep.json: JSON nested deeper than 200 levels");
  EXPECT_EQ(ErrorOf<DataError>([&] { ParseJson(nested(kMaxJsonDepth + 1, "{\"a\":", "}"), "deep.json"); }),
            "deep.json: JSON nested deeper than 200 levels");
  // 100k deep, closed or not (the crash of issue 14 row 1): the same short message.
  EXPECT_EQ(ErrorOf<DataError>([] { ParseJson(std::string(100000, '[') + std::string(100000, ']'), "pred.json"); }),
            "pred.json: JSON nested deeper than 200 levels");
  EXPECT_EQ(ErrorOf<DataError>([] { ParseJson("{\"fx\": " + std::string(100000, '['), "camera.json"); }),
            "camera.json: JSON nested deeper than 200 levels");
  // Brackets inside strings do not count.
  EXPECT_EQ(ParseJson("[\"" + std::string(1000, '[') + "\"]", "s.json")[0].get<std::string>().size(), 1000u);
}

TEST(StrictJson, ParseJsonRejectsDuplicateKeys) {
  EXPECT_EQ(ErrorOf<DataError>([] { ParseJson("{\"fx\": 500, \"fy\": 500, \"fx\": 5}", "camera.json"); }),
            "camera.json: duplicate key \"fx\"");
  EXPECT_EQ(ErrorOf<DataError>([] { ParseJson("{\"pcd0100\": [], \"pcd0101\": [{\"x\": 1, \"x\": 1}]}", "pred.json"); }),
            "pred.json: duplicate key \"x\"");
  // The same key in different objects, or an object key equal to a key of its parent, is fine.
  const nlohmann::json j =
      ParseJson("{\"a\": {\"x\": 1, \"a\": 2}, \"b\": [{\"x\": 1}, {\"x\": 2}], \"x\": 3}", "ok.json");
  EXPECT_EQ(j.at("b").at(1).at("x"), 2);
  EXPECT_EQ(j.at("x"), 3);
  // A key spelt with an escape is the same key, and its control bytes are escaped in the message.
  EXPECT_EQ(ErrorOf<DataError>([] { ParseJson("{\"fx\": 1, \"f\\u0078\": 2}", "c.json"); }),
            "c.json: duplicate key \"fx\"");
  const std::string e = ErrorOf<DataError>([] { ParseJson("{\"\\u001b[31m\": 1, \"\\u001b[31m\": 2}", "c.json"); });
  EXPECT_EQ(e, "c.json: duplicate key \"\\x1B[31m\"");
}

TEST(StrictJson, SyntaxErrorsQuoteTheTextEscapedAndShort) {
  EXPECT_EQ(ErrorOf<DataError>([] { ParseJson("{\"a\": x}", "cam.json"); }),
            "cam.json: invalid JSON at byte 7 near \"x}\"");
  // Escape codes, NUL and binary bytes never reach the terminal; a long tail is cut.
  const std::string bad = std::string("{\"a\": \x1b[2J\0\xff", 12) + std::string(10000, 'z');
  const std::string e = ErrorOf<DataError>([&] { ParseJson(bad, "cam.json"); });
  EXPECT_EQ(e.rfind("cam.json: invalid JSON at byte 7 near \"\\x1B[2J\\x00\\xFFzzz", 0), 0u) << e;
  EXPECT_LT(e.size(), 80u) << e;
  EXPECT_EQ(e.find('\x1b'), std::string::npos);
  // A number too large for a double: the reason, shortened.
  const std::string big = ErrorOf<DataError>([] { ParseJson("[1" + std::string(5000, '0') + "]", "n.json"); });
  EXPECT_EQ(big.rfind("n.json: invalid JSON (", 0), 0u) << big;
  EXPECT_LT(big.size(), 200u);
}

TEST(StrictJson, ErrorsShortenHugeValues) {
  // Issue 14 row 2: a 10k-element value in an error is summarised, not dumped.
  std::string text = "{\"fx\": [";
  for (int k = 0; k < 10000; ++k) text += (k ? "," : "") + std::to_string(k);
  text += "]}";
  const nlohmann::json j = ParseJson(text, "camera.json");
  ObjectReader r(j, "camera.json");
  const std::string e = ErrorOf<DataError>([&] { r.Number("fx"); });
  EXPECT_EQ(e.rfind("camera.json: key \"fx\" must be a number, got [0,1,2,", 0), 0u) << e;
  EXPECT_LT(e.size(), 140u);
  // An unknown key of 10k characters is cut too.
  const nlohmann::json k = ParseJson("{\"" + std::string(10000, 'k') + "\": 1}", "m.json");
  const std::string u = ErrorOf<DataError>([&] { ObjectReader(k, "m.json").Finish(); });
  EXPECT_LT(u.size(), 100u) << u;
  EXPECT_NE(u.find("kkk...\""), std::string::npos) << u;
}

TEST(QuoteForMessage, EscapesControlAndBinaryBytesAndCuts) {
  EXPECT_EQ(QuoteForMessage("1 2"), "\"1 2\"");
  EXPECT_EQ(QuoteForMessage(std::string("a\0b", 3)), "\"a\\x00b\"");
  EXPECT_EQ(QuoteForMessage("\x1b[31mred\x7f\t\r\n"), "\"\\x1B[31mred\\x7F\\x09\\x0D\\x0A\"");
  EXPECT_EQ(QuoteForMessage("say \"hi\" \\"), "\"say \\\"hi\\\" \\\\\"");
  // Valid UTF-8 stays; stray bytes, C1 controls (U+009B is a CSI) and overlong forms do not.
  EXPECT_EQ(QuoteForMessage("caf\xc3\xa9"), "\"caf\xc3\xa9\"");
  EXPECT_EQ(QuoteForMessage("\xff\xc2\x9b\xc0\xaf"), "\"\\xFF\\xC2\\x9B\\xC0\\xAF\"");
  EXPECT_EQ(QuoteForMessage("\xe2\x82"), "\"\\xE2\\x82\"");  // a sequence cut short
  // At most max_chars, never cutting an escape or a UTF-8 sequence.
  const std::string long_text(100000, 'a');
  EXPECT_EQ(QuoteForMessage(long_text).size(), 80u);
  EXPECT_EQ(QuoteForMessage(long_text, 10), "\"aaaaa...\"");
  EXPECT_EQ(QuoteForMessage(std::string(100, '\x01'), 13), "\"\\x01\\x01...\"");
  EXPECT_EQ(EscapeForMessage("abcdefghij", 10), "abcdefghij");  // exactly fits: no cut
  EXPECT_EQ(EscapeForMessage("abcdefghijk", 10), "abcdefg...");
  std::string accents;
  for (int k = 0; k < 50; ++k) accents += "\xc3\xa9";
  EXPECT_EQ(EscapeForMessage(accents, 8), "\xc3\xa9\xc3\xa9...");
}

}  // namespace
}  // namespace graspkit::config
