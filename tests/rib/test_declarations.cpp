// Parameter tokens "[class] [type] ['[' n ']'] name", the standard names and Declare.
#include <catch2/catch.hpp>

#include <string>

#include "reyes/rib/declarations.h"

namespace reyes::rib {
namespace {

// The resolved token as an inline declaration, or the error.
std::string resolve(std::string_view token, const DeclarationTable& table = {}) {
  std::string error;
  std::optional<Declaration> declaration = resolveParameterToken(token, table, error);
  return declaration ? declaration->str() : "error: " + error;
}

std::string declare(std::string_view name, std::string_view declaration) {
  std::string error;
  std::optional<Declaration> parsed = parseDeclare(name, declaration, error);
  return parsed ? parsed->str() : "error: " + error;
}

TEST_CASE("standard names are predeclared as in RISpec", "[rib][declarations]") {
  CHECK(resolve("P") == "vertex point P");
  CHECK(resolve("Pw") == "vertex hpoint Pw");
  CHECK(resolve("Pz") == "vertex float Pz");
  CHECK(resolve("N") == "varying normal N");
  CHECK(resolve("Cs") == "varying color Cs");
  CHECK(resolve("Os") == "varying color Os");
  CHECK(resolve("st") == "varying float[2] st");
  CHECK(resolve("width") == "varying float width");
  CHECK(resolve("constantwidth") == "constant float constantwidth");
  CHECK(resolve("fov") == "uniform float fov");
  CHECK(resolve("intensity") == "uniform float intensity");
  CHECK(resolve("lightcolor") == "uniform color lightcolor");
  CHECK(resolve("from") == "uniform point from");
  CHECK(resolve("texturename") == "uniform string texturename");
  CHECK(resolve("Kd") == "uniform float Kd");
  CHECK(resolve("bucketsize") == "uniform integer[2] bucketsize");
  CHECK(resolve("othreshold") == "uniform color othreshold");
}

TEST_CASE("inline declarations give class, type, array size and name", "[rib][declarations]") {
  CHECK(resolve("varying color Cs") == "varying color Cs");
  CHECK(resolve("vertex float foo") == "vertex float foo");
  CHECK(resolve("facevarying normal n2") == "facevarying normal n2");
  CHECK(resolve("facevertex point q") == "facevertex point q");
  CHECK(resolve("constant matrix m") == "constant matrix m");
  CHECK(resolve("float[2] foo") == "uniform float[2] foo");
  CHECK(resolve("  uniform  float [ 3 ]  x ") == "uniform float[3] x");
  CHECK(resolve("string[2]names") == "uniform string[2] names");
}

TEST_CASE("int is a synonym of integer", "[rib][declarations]") {
  CHECK(resolve("int samples") == "uniform integer samples");
  CHECK(resolve("integer samples") == "uniform integer samples");
}

TEST_CASE("a class without a type keeps the declared type", "[rib][declarations]") {
  CHECK(resolve("uniform Cs") == "uniform color Cs");
  CHECK(resolve("constant st") == "constant float[2] st");
}

TEST_CASE("a type without a class keeps the declared class if the type matches",
          "[rib][declarations]") {
  CHECK(resolve("point P") == "vertex point P");
  CHECK(resolve("color Cs") == "varying color Cs");
  CHECK(resolve("float Cs") == "uniform float Cs");
  CHECK(resolve("float betaR") == "uniform float betaR");
}

TEST_CASE("parameter token errors", "[rib][declarations]") {
  CHECK(resolve("foo") ==
        "error: undeclared parameter \"foo\" (give its type inline, as \"TYPE foo\", or "
        "Declare it)");
  CHECK(resolve("varying colour Cs") ==
        "error: invalid parameter declaration \"varying colour Cs\": unknown type \"colour\"");
  CHECK(resolve("colour Cs") ==
        "error: invalid parameter declaration \"colour Cs\": unknown type \"colour\"");
  CHECK(resolve("float a b") ==
        "error: invalid parameter declaration \"float a b\": unexpected \"b\"");
  CHECK(resolve("varying float") ==
        "error: invalid parameter declaration \"varying float\": missing name");
  CHECK(resolve("") == "error: invalid parameter declaration \"\": missing name");
  CHECK(resolve("uniform foo") ==
        "error: invalid parameter declaration \"uniform foo\": no type, and \"foo\" is not "
        "declared");
  CHECK(resolve("varying [2] x") ==
        "error: invalid parameter declaration \"varying [2] x\": an array size needs a type");
  CHECK(resolve("float[2 x") ==
        "error: invalid parameter declaration \"float[2 x\": missing ']' after the array size");
  CHECK(resolve("float ] x") ==
        "error: invalid parameter declaration \"float ] x\": unexpected \"]\"");
}

TEST_CASE("array sizes are integers from 1 to the cap", "[rib][declarations]") {
  const std::string why = ": array size must be an integer from 1 to 65536";
  CHECK(resolve("float[0] x") == "error: invalid parameter declaration \"float[0] x\"" + why);
  CHECK(resolve("float[-2] x") == "error: invalid parameter declaration \"float[-2] x\"" + why);
  CHECK(resolve("float[2.5] x") == "error: invalid parameter declaration \"float[2.5] x\"" + why);
  CHECK(resolve("float[] x") == "error: invalid parameter declaration \"float[] x\"" + why);
  CHECK(resolve("float[1000000000] x") ==
        "error: invalid parameter declaration \"float[1000000000] x\"" + why);
  CHECK(resolve("float[99999999999999999999] x") ==
        "error: invalid parameter declaration \"float[99999999999999999999] x\"" + why);
  CHECK(resolve("float[65536] x") == "uniform float[65536] x");
}

TEST_CASE("values per element are type size times array size", "[rib][declarations]") {
  CHECK(componentCount(ParamType::Float) == 1);
  CHECK(componentCount(ParamType::Integer) == 1);
  CHECK(componentCount(ParamType::String) == 1);
  CHECK(componentCount(ParamType::Color) == 3);
  CHECK(componentCount(ParamType::Point) == 3);
  CHECK(componentCount(ParamType::Vector) == 3);
  CHECK(componentCount(ParamType::Normal) == 3);
  CHECK(componentCount(ParamType::HPoint) == 4);
  CHECK(componentCount(ParamType::Matrix) == 16);
  CHECK(Declaration{"x", StorageClass::Vertex, ParamType::Color, 2}.componentsPerElement() == 6);
}

TEST_CASE("Declare takes a declaration without a name", "[rib][declarations]") {
  CHECK(declare("foo", "uniform float[2]") == "uniform float[2] foo");
  CHECK(declare("foo", "float") == "uniform float foo");
  CHECK(declare("foo", "varying color") == "varying color foo");
}

TEST_CASE("Declare errors", "[rib][declarations]") {
  CHECK(declare("foo", "") == "error: invalid declaration \"\" for \"foo\": missing type");
  CHECK(declare("foo", "varying") ==
        "error: invalid declaration \"varying\" for \"foo\": missing type");
  CHECK(declare("foo", "float foo") ==
        "error: invalid declaration \"float foo\" for \"foo\": unexpected \"foo\"");
  CHECK(declare("foo", "colour") ==
        "error: invalid declaration \"colour\" for \"foo\": unknown type \"colour\"");
  CHECK(declare("foo", "float[0]") ==
        "error: invalid declaration \"float[0]\" for \"foo\": array size must be an integer "
        "from 1 to 65536");
  CHECK(declare("my var", "float") == "error: invalid name \"my var\" in Declare");
  CHECK(declare("", "float") == "error: invalid name \"\" in Declare");
}

TEST_CASE("Declare adds and replaces names in a table", "[rib][declarations]") {
  DeclarationTable table;
  std::string error;
  table.declare(*parseDeclare("foo", "varying point", error));
  table.declare(*parseDeclare("Kd", "uniform color", error));
  CHECK(resolve("foo", table) == "varying point foo");
  CHECK(resolve("Kd", table) == "uniform color Kd");
  CHECK(resolve("Kd") == "uniform float Kd");  // a fresh table is standard
}

}  // namespace
}  // namespace reyes::rib
