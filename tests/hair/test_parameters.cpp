// Surface "hair" parameters (interface.md §2): names, types, defaults, setHairParameter and its
// errors.
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <string>

#include "hair/hair_parameters.h"

using hair::HairParameters;
using hair::ParameterType;
using shading::Color;

namespace {

std::string set(HairParameters& p, std::string_view name, std::vector<float> values) {
  return hair::setHairParameter(p, name, std::span<const float>(values));
}
std::string set(HairParameters& p, std::string_view name, const char* value) {
  return hair::setHairParameter(p, name, std::string_view(value));
}

bool sameParameters(const HairParameters& a, const HairParameters& b) {
  return a.Cr == b.Cr && a.Ir == b.Ir && a.alphaR == b.alphaR && a.betaR == b.betaR &&
         a.Ctt == b.Ctt && a.Itt == b.Itt && a.alphaTT == b.alphaTT && a.betaTT == b.betaTT &&
         a.gammaTT == b.gammaTT && a.Ctrt == b.Ctrt && a.Itrt == b.Itrt &&
         a.alphaTRT == b.alphaTRT && a.betaTRT == b.betaTRT && a.Ig == b.Ig &&
         a.gammaG == b.gammaG && a.phiG == b.phiG && a.phiGjitter == b.phiGjitter && a.Kd == b.Kd &&
         a.lobeShape == b.lobeShape;
}

}  // namespace

TEST_CASE("hair parameters have the names types and defaults of the interface",
          "[hair][parameters]") {
  const std::map<std::string, ParameterType> expected{
      {"Cr", ParameterType::Color},         {"Ir", ParameterType::Float},
      {"alphaR", ParameterType::Float},     {"betaR", ParameterType::Float},
      {"Ctt", ParameterType::Color},        {"Itt", ParameterType::Float},
      {"alphaTT", ParameterType::Float},    {"betaTT", ParameterType::Float},
      {"gammaTT", ParameterType::Float},    {"Ctrt", ParameterType::Color},
      {"Itrt", ParameterType::Float},       {"alphaTRT", ParameterType::Float},
      {"betaTRT", ParameterType::Float},    {"Ig", ParameterType::Float},
      {"gammaG", ParameterType::Float},     {"phiG", ParameterType::Float},
      {"phiGjitter", ParameterType::Float}, {"Kd", ParameterType::Float},
      {"lobeshape", ParameterType::String}};
  std::map<std::string, ParameterType> listed;
  for (const hair::HairParameterInfo& info : hair::hairParameterInfo())
    listed[std::string(info.name)] = info.type;
  CHECK(listed == expected);
  for (const auto& [name, type] : expected) {
    const hair::HairParameterInfo* info = hair::findHairParameter(name);
    REQUIRE(info != nullptr);
    CHECK(info->type == type);
  }
  CHECK(hair::findHairParameter("betar") == nullptr);  // names are case-sensitive

  const HairParameters d;
  CHECK(d.Cr == Color{1, 1, 1});
  CHECK(d.Ir == 1);
  CHECK(d.alphaR == -7.5f);
  CHECK(d.betaR == 7.5f);
  CHECK_FALSE(d.Ctt.has_value());
  CHECK(d.Itt == 1);
  CHECK(d.resolvedAlphaTT() == 3.75f);
  CHECK(d.resolvedBetaTT() == 3.75f);
  CHECK(d.gammaTT == 30);
  CHECK_FALSE(d.Ctrt.has_value());
  CHECK(d.Itrt == 1);
  CHECK(d.resolvedAlphaTRT() == 11.25f);
  CHECK(d.resolvedBetaTRT() == 15);
  CHECK(d.Ig == 2);
  CHECK(d.gammaG == 15);
  CHECK(d.phiG == 37.5f);
  CHECK(d.phiGjitter == 7.5f);
  CHECK(d.Kd == 0);
  CHECK(d.lobeShape == hair::LobeShape::Gaussian);
}

TEST_CASE("setHairParameter sets every parameter", "[hair][parameters]") {
  HairParameters p;
  CHECK(set(p, "Cr", {0.1f, 0.2f, 0.3f}).empty());
  CHECK(p.Cr == Color{0.1f, 0.2f, 0.3f});
  CHECK(set(p, "Ctt", {0.4f, 0.5f, 0.6f}).empty());
  CHECK(p.Ctt == Color{0.4f, 0.5f, 0.6f});
  CHECK(set(p, "Ctrt", {0.7f, 0.8f, 0.9f}).empty());
  CHECK(p.Ctrt == Color{0.7f, 0.8f, 0.9f});
  const std::pair<const char*, float HairParameters::*> plain[] = {
      {"Ir", &HairParameters::Ir},
      {"alphaR", &HairParameters::alphaR},
      {"betaR", &HairParameters::betaR},
      {"Itt", &HairParameters::Itt},
      {"gammaTT", &HairParameters::gammaTT},
      {"Itrt", &HairParameters::Itrt},
      {"Ig", &HairParameters::Ig},
      {"gammaG", &HairParameters::gammaG},
      {"phiG", &HairParameters::phiG},
      {"phiGjitter", &HairParameters::phiGjitter},
      {"Kd", &HairParameters::Kd}};
  float value = 1.25f;
  for (const auto& [name, field] : plain) {
    value += 1;
    INFO(name);
    CHECK(set(p, name, {value}).empty());
    CHECK(p.*field == value);
  }
  CHECK(set(p, "alphaTT", {-2}).empty());
  CHECK(p.resolvedAlphaTT() == -2);
  CHECK(set(p, "betaTT", {3}).empty());
  CHECK(p.resolvedBetaTT() == 3);
  CHECK(set(p, "alphaTRT", {4}).empty());
  CHECK(p.resolvedAlphaTRT() == 4);
  CHECK(set(p, "betaTRT", {5}).empty());
  CHECK(p.resolvedBetaTRT() == 5);
  CHECK(set(p, "lobeshape", "cauchy").empty());
  CHECK(p.lobeShape == hair::LobeShape::Cauchy);
  CHECK(set(p, "lobeshape", "gaussian").empty());
  CHECK(p.lobeShape == hair::LobeShape::Gaussian);
}

TEST_CASE("setHairParameter rejects bad names counts and strings", "[hair][parameters]") {
  HairParameters p;
  p.betaR = 6;
  p.lobeShape = hair::LobeShape::Cauchy;
  const HairParameters before = p;
  const auto rejected = [&](const std::string& message, const char* mentions) {
    INFO("message: " << message);
    CHECK_FALSE(message.empty());
    CHECK(message.find(mentions) != std::string::npos);
    CHECK(sameParameters(p, before));  // the parameter keeps its previous value
  };
  rejected(set(p, "betaX", {1}), "betaX");                   // unknown name
  rejected(set(p, "BetaR", {1}), "BetaR");                   // case matters
  rejected(set(p, "", {1}), "unknown");                      // empty name
  rejected(set(p, "betaR", std::vector<float>{}), "betaR");  // too few values
  rejected(set(p, "betaR", {1, 2}), "betaR");                // too many values
  rejected(set(p, "Cr", {0.5f}), "Cr");                      // a colour takes 3
  rejected(set(p, "Cr", {0.5f, 0.5f, 0.5f, 0.5f}), "Cr");
  rejected(set(p, "lobeshape", {1}), "lobeshape");  // a string parameter
  rejected(set(p, "betaR", "5"), "betaR");          // a float parameter
  rejected(set(p, "nosuch", "cauchy"), "nosuch");
  rejected(set(p, "lobeshape", "gauss"), "gauss");  // bad lobe shapes
  rejected(set(p, "lobeshape", "Gaussian"), "Gaussian");
  rejected(set(p, "lobeshape", ""), "lobeshape");
}

TEST_CASE("non-finite values set by name are rejected by sanitizing", "[hair][parameters]") {
  // setHairParameter may take a NaN (and leave it to the sanitizer) or refuse it; either way the
  // BSDF never sees it and the user gets an error.
  HairParameters p;
  const std::string setMessage = set(p, "betaR", {std::nanf("")});
  const auto messages = hair::sanitizeHairParameters(p);
  bool reported = !setMessage.empty();
  for (const auto& m : messages)
    reported |= m.isError && m.text.find("betaR") != std::string::npos;
  CHECK(reported);
  CHECK(std::isfinite(p.betaR));
}
