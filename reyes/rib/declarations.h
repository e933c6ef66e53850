// Parameter declarations: "[class] [type] ['[' n ']'] name" (RISpec 3.2, section 3.1), the
// standard predeclared names, and those added by Declare.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace reyes::rib {

enum class StorageClass { Constant, Uniform, Varying, Vertex, FaceVarying, FaceVertex };
enum class ParamType { Float, Integer, String, Color, Point, Vector, Normal, HPoint, Matrix };

std::string_view toString(StorageClass storageClass);
std::string_view toString(ParamType type);  // "integer" for both spellings
// Values per element: 1 for float, integer and string, 3 for color, point, vector and
// normal, 4 for hpoint, 16 for matrix.
int componentCount(ParamType type);

// `type[n]` declarations are capped: a RIB file must not make us allocate per its say-so.
constexpr int maxArraySize = 65536;

struct Declaration {
  std::string name;
  StorageClass storageClass = StorageClass::Uniform;
  ParamType type = ParamType::Float;
  int arraySize = 1;  // n of "type[n]"

  // Values per element: componentCount(type) × arraySize.
  int componentsPerElement() const { return componentCount(type) * arraySize; }
  // "varying float[2]": class, type and array size.
  std::string typeString() const;
  // "varying float[2] st": the inline declaration that states this one in full.
  std::string str() const { return typeString() + " " + name; }
};

// The names in scope: RISpec's standard ones plus those added by Declare.
class DeclarationTable {
 public:
  DeclarationTable();  // the standard declarations

  const Declaration* find(std::string_view name) const;
  void declare(Declaration declaration);

 private:
  std::map<std::string, Declaration, std::less<>> declarations_;
};

// Resolves a parameter token: a bare name in scope ("Kd") or an inline declaration
// ("varying color Cs", "float[2] st"). A class without a type keeps the declared type; a
// type without a class keeps the declared class when the declared type is the same (so that
// "point P" stays vertex) and is uniform otherwise, as in RISpec. On failure returns nullopt
// and says why in `error`.
std::optional<Declaration> resolveParameterToken(std::string_view token,
                                                 const DeclarationTable& table, std::string& error);

// The declaration string of a Declare request ("uniform float[2]"), which names a type and
// no name. On failure returns nullopt and says why in `error`.
std::optional<Declaration> parseDeclare(std::string_view name, std::string_view declaration,
                                        std::string& error);

}  // namespace reyes::rib
