// Typed parameter lists: reading "token" value pairs, value checks and class counts.
#include <catch2/catch.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "reyes/rib/param_list.h"
#include "test_helpers.h"

namespace reyes::rib {
namespace {

ParamList read(std::string_view text, Diagnostics& diag, ParamUse use = ParamUse::Request) {
  Tokenizer tokenizer(text, test::sourceNamed("p.rib"), diag);
  DeclarationTable declarations;
  return readParamList(tokenizer, declarations, use, diag);
}

TEST_CASE("a parameter value may be bare or an array", "[rib][params]") {
  Diagnostics diag;
  ParamList params =
      read(R"("fov" 40 "Kd" [0.5] "texturename" "a.tx" "string shader" ["x"])", diag);
  CHECK(diag.str().empty());
  REQUIRE(params.size() == 4);
  CHECK(params.find("fov")->floats == std::vector<float>{40});
  CHECK(params.find("Kd")->floats == std::vector<float>{0.5f});
  CHECK(params.find("texturename")->strings == std::vector<std::string>{"a.tx"});
  CHECK(params.find("shader")->strings == std::vector<std::string>{"x"});
  CHECK(params.find("nothing") == nullptr);
}

TEST_CASE("parameters carry their resolved declaration and the token's position", "[rib][params]") {
  Diagnostics diag;
  ParamList params = read("\"Cs\" [1 0 0]\n  \"varying float[2] uv\" [0 1 2 3]\n\"int n\" 3", diag);
  CHECK(diag.str().empty());
  REQUIRE(params.size() == 3);
  const Param& cs = *params.find("Cs");
  CHECK(cs.storageClass == StorageClass::Varying);
  CHECK(cs.type == ParamType::Color);
  CHECK(cs.arraySize == 1);
  CHECK(cs.elementCount() == 1);
  CHECK((cs.location.line == 1 && cs.location.column == 1));
  CHECK(cs.location.str() == "p.rib:1:1");
  const Param& uv = *params.find("uv");
  CHECK(uv.str() == "varying float[2] uv");
  CHECK(uv.valueCount() == 4);
  CHECK(uv.elementCount() == 2);
  CHECK((uv.location.line == 2 && uv.location.column == 3));
  const Param& n = *params.find("n");
  CHECK(n.type == ParamType::Integer);
  CHECK(n.ints == std::vector<int>{3});
  CHECK(n.floats.empty());
}

TEST_CASE("integer parameters hold ints and reject fractions", "[rib][params]") {
  Diagnostics diag;
  ParamList params =
      read(R"("integer a" [1 -2 2147483647] "integer b" [1 2.5] "integer c" 3e9)", diag);
  CHECK(diag.str() ==
        "p.rib:1:46: error: parameter \"b\": expected integers, found 2.5\n"
        "p.rib:1:63: error: parameter \"c\": expected integers, found 3e9\n");
  REQUIRE(params.size() == 1);
  CHECK(params.find("a")->ints == std::vector<int>{1, -2, 2147483647});
}

TEST_CASE("numeric parameters need numbers and string parameters strings", "[rib][params]") {
  Diagnostics diag;
  ParamList params = read(R"("Kd" "high" "texturename" [1] "Ks" 1)", diag);
  CHECK(diag.str() ==
        "p.rib:1:6: error: parameter \"Kd\": expected uniform float values, found strings\n"
        "p.rib:1:27: error: parameter \"texturename\": expected uniform string values, found "
        "numbers\n");
  REQUIRE(params.size() == 1);
  CHECK(params.find("Ks"));
}

TEST_CASE("request parameters hold whole elements", "[rib][params]") {
  Diagnostics diag;
  ParamList params =
      read(R"("lightcolor" [1 1] "float[2] f" [1 2 3] "Kd" [] "from" [0 0 1 2 3 4])", diag);
  CHECK(diag.str() ==
        "p.rib:1:14: error: parameter \"lightcolor\" (uniform color) has 2 values, not a "
        "multiple of 3\n"
        "p.rib:1:33: error: parameter \"f\" (uniform float[2]) has 3 values, not a multiple "
        "of 2\n"
        "p.rib:1:46: error: parameter \"Kd\" (uniform float) has 0 values, not a multiple of 1\n");
  REQUIRE(params.size() == 1);
  CHECK(params.find("from")->elementCount() == 2);
}

TEST_CASE("primitive parameters are left to the primitive to count", "[rib][params]") {
  Diagnostics diag;
  ParamList params = read(R"("P" [0 0 0 1] "width" [])", diag, ParamUse::Primitive);
  CHECK(diag.str().empty());
  CHECK(params.size() == 2);
}

TEST_CASE("an undeclared parameter is reported and the rest are kept", "[rib][params]") {
  Diagnostics diag;
  ParamList params = read(R"("betaR" 5 "float betaR" 6 "colour Ctt" [1 1 1] "Kd" 1)", diag);
  CHECK(diag.str() ==
        "p.rib:1:1: error: undeclared parameter \"betaR\" (give its type inline, as "
        "\"TYPE betaR\", or Declare it)\n"
        "p.rib:1:27: error: invalid parameter declaration \"colour Ctt\": unknown type "
        "\"colour\"\n");
  REQUIRE(params.size() == 2);
  CHECK(params.find("betaR")->floats == std::vector<float>{6});
}

TEST_CASE("a parameter given twice is a warning and the last one wins", "[rib][params]") {
  Diagnostics diag;
  ParamList params = read(R"("Kd" 1 "Ks" 2 "Kd" 3)", diag);
  CHECK(diag.str() == "p.rib:1:15: warning: parameter \"Kd\" given twice: the last one is used\n");
  REQUIRE(params.size() == 2);
  CHECK(params.find("Kd")->floats == std::vector<float>{3});
}

TEST_CASE("a list holds at most maxParameters parameters", "[rib][params]") {
  std::string text;
  for (std::size_t i = 0; i <= maxParameters; ++i)
    text += "\"float p" + std::to_string(i) + "\" 1\n";
  Diagnostics diag;
  ParamList params = read(text, diag);
  CHECK(diag.str() ==
        "p.rib:1025:1: error: too many parameters (at most 1024): the rest of the "
        "request is ignored\n");
  CHECK(params.size() == maxParameters);
}

TEST_CASE("a parameter without a value is an error", "[rib][params]") {
  Diagnostics diag;
  ParamList params = read("\"Kd\" 1 \"Ks\"\nWorldBegin", diag);
  CHECK(diag.str() == "p.rib:1:8: error: parameter \"Ks\" has no value\n");
  CHECK(params.size() == 1);
}

TEST_CASE("a number where a parameter name belongs ends the list", "[rib][params]") {
  Diagnostics diag;
  Tokenizer tokenizer("\"Kd\" 1 2 \"Ks\" 3 Sphere", test::sourceNamed("p.rib"), diag);
  ParamList params = readParamList(tokenizer, DeclarationTable(), ParamUse::Request, diag);
  CHECK(diag.str() == "p.rib:1:8: error: expected a parameter name (a string), found 2\n");
  CHECK(params.size() == 1);
  CHECK(tokenizer.current().lexeme == "Sphere");
}

TEST_CASE("arrays hold numbers or strings, never both", "[rib][params]") {
  Diagnostics diag;
  ParamList params = read(R"("Kd" 1 "float f" [1 2 "x" 3] "Ks" 1)", diag);
  CHECK(diag.str() == "p.rib:1:23: error: an array holds numbers or strings, never both\n");
  CHECK(params.size() == 1);
}

TEST_CASE("arrays do not nest", "[rib][params]") {
  Diagnostics diag;
  read(R"("float f" [1 [2]])", diag);
  CHECK(diag.str() == "p.rib:1:14: error: arrays do not nest\n");
}

TEST_CASE("an array must be closed before the next request", "[rib][params]") {
  Diagnostics diag;
  read("\"float f\" [1 2\nWorldBegin", diag);
  CHECK(diag.str() == "p.rib:1:11: error: unterminated array: missing ']' before WorldBegin\n");
  Diagnostics diag2;
  read("\"float f\" [1 2", diag2);
  CHECK(diag2.str() == "p.rib:1:11: error: unterminated array: missing ']' before end of input\n");
}

TEST_CASE("a lexical error inside a value is reported once", "[rib][params]") {
  Diagnostics diag;
  ParamList params = read(R"("Kd" [1 1.2.3] "Ks" 1)", diag);
  CHECK(diag.str() == "p.rib:1:9: error: invalid number \"1.2.3\"\n");
  CHECK(params.empty());
}

Param makeParam(std::string_view declaration, std::size_t values) {
  std::string error;
  Param param;
  static_cast<Declaration&>(param) = *resolveParameterToken(declaration, DeclarationTable(), error);
  param.floats.assign(values, 1.0f);
  param.location = {test::sourceNamed("c.rib"), 3, 7};
  return param;
}

TEST_CASE("checkCount accepts the exact count", "[rib][params]") {
  Diagnostics diag;
  Param p = makeParam("P", 12);
  CHECK(checkCount(p, 4, diag));
  CHECK(diag.str().empty());
}

TEST_CASE("checkCount: too few values is an error at the parameter", "[rib][params]") {
  Diagnostics diag;
  Param p = makeParam("P", 11);
  CHECK_FALSE(checkCount(p, 4, diag));
  CHECK(diag.str() ==
        "c.rib:3:7: error: parameter \"P\" (vertex point) has 11 values; 4 elements need 12\n");
}

TEST_CASE("checkCount: too many values is a warning and the extra are dropped", "[rib][params]") {
  Diagnostics diag;
  Param p = makeParam("varying float[2] st2", 5);
  CHECK(checkCount(p, 1, diag));
  CHECK(diag.str() ==
        "c.rib:3:7: warning: parameter \"st2\" (varying float[2]) has 5 values; 1 element "
        "needs 2: the extra values are ignored\n");
  CHECK(p.floats.size() == 2);
  CHECK(diag.errorCount() == 0);
}

TEST_CASE("checkCount survives absurd expected counts", "[rib][params]") {
  Diagnostics diag;
  Param p = makeParam("P", 12);
  CHECK_FALSE(checkCount(p, SIZE_MAX / 2, diag));
  CHECK(diag.errorCount() == 1);
}

TEST_CASE("checkCounts uses each parameter's class", "[rib][params]") {
  ParamList params;
  params.add(makeParam("P", 3 * 8));
  params.add(makeParam("width", 4));
  params.add(makeParam("uniform color Cs", 3 * 2));
  params.add(makeParam("constantwidth", 1));
  ClassCounts counts;
  counts.uniform = 2;
  counts.varying = 4;
  counts.vertex = 8;
  Diagnostics diag;
  CHECK(checkCounts(params, counts, diag));
  CHECK(diag.str().empty());
  counts.vertex = 9;
  CHECK_FALSE(checkCounts(params, counts, diag));
  CHECK(diag.errorCount() == 1);
}

TEST_CASE("parseParameterList reads a --surface argument", "[rib][params]") {
  Diagnostics diag;
  ParamList params =
      parseParameterList(R"("float betaR" [5] "color Ctrt" [0.6 0.4 0.2])", "--surface", diag);
  CHECK(diag.str().empty());
  REQUIRE(params.size() == 2);
  CHECK(params.find("betaR")->floats == std::vector<float>{5});
  CHECK(params.find("Ctrt")->type == ParamType::Color);
  CHECK(params.find("Ctrt")->floats == std::vector<float>{0.6f, 0.4f, 0.2f});
}

TEST_CASE("parseParameterList reports errors in its source name", "[rib][params]") {
  Diagnostics diag;
  ParamList params = parseParameterList(R"("float betaR" [5] "Kd" "x" "Ks" 1)", "--surface", diag);
  CHECK(diag.str() ==
        "--surface:1:24: error: parameter \"Kd\": expected uniform float values, found "
        "strings\n");
  CHECK(params.size() == 2);
}

TEST_CASE("parseParameterList: a bare word ends the list", "[rib][params]") {
  Diagnostics diag;
  ParamList params = parseParameterList(R"("float betaR" 5 Ir 2 "Ks" 1)", "--surface", diag);
  CHECK(diag.str() == "--surface:1:17: error: expected a parameter name (a string), found Ir\n");
  CHECK(params.size() == 1);
  Diagnostics diag2;
  parseParameterList(R"("Kd" 1 2 Ir 2)", "--surface", diag2);
  CHECK(diag2.str() == "--surface:1:8: error: expected a parameter name (a string), found 2\n");
}

TEST_CASE("parseParameterList of an empty string is empty", "[rib][params]") {
  Diagnostics diag;
  CHECK(parseParameterList("  # nothing", "--surface", diag).empty());
  CHECK(diag.str().empty());
}

}  // namespace
}  // namespace reyes::rib
