#pragma once
// Internal: a minimal XML tree, enough to read the MJCF files of shared/assets/mujoco and to
// merge them into one scene (MuJoCo 2.2.2 has no <attach>). Elements and attributes only:
// comments, the prolog and character data are dropped (MJCF uses none of the latter).
// Attribute values are kept as written (entities undecoded) and written back unchanged.

#include <string>
#include <utility>
#include <vector>

namespace graspkit::sim::internal {

struct XmlNode {
  std::string tag;
  std::vector<std::pair<std::string, std::string>> attrs;
  std::vector<XmlNode> children;

  const std::string* Attr(const std::string& name) const;
  void SetAttr(const std::string& name, const std::string& value);
  // The first direct child with this tag, or nullptr.
  XmlNode* Child(const std::string& tag);
  const XmlNode* Child(const std::string& tag) const;
  // Depth-first search for an element with this tag and name="...".
  XmlNode* FindNamed(const std::string& tag, const std::string& name);
};

// Parses a document; `what` names it in errors. Throws DataError with the offset of a syntax
// error.
XmlNode ParseXml(const std::string& text, const std::string& what);

// Writes an element and its subtree, indented.
std::string WriteXml(const XmlNode& node, int indent = 0);

}  // namespace graspkit::sim::internal
