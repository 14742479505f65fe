#include "xml_lite.h"

#include <cctype>
#include <sstream>

#include "graspkit/core/error.h"

namespace graspkit::sim::internal {

const std::string* XmlNode::Attr(const std::string& name) const {
  for (const auto& [k, v] : attrs) {
    if (k == name) return &v;
  }
  return nullptr;
}

void XmlNode::SetAttr(const std::string& name, const std::string& value) {
  for (auto& [k, v] : attrs) {
    if (k == name) {
      v = value;
      return;
    }
  }
  attrs.emplace_back(name, value);
}

XmlNode* XmlNode::Child(const std::string& t) {
  for (XmlNode& c : children) {
    if (c.tag == t) return &c;
  }
  return nullptr;
}

const XmlNode* XmlNode::Child(const std::string& t) const {
  for (const XmlNode& c : children) {
    if (c.tag == t) return &c;
  }
  return nullptr;
}

XmlNode* XmlNode::FindNamed(const std::string& t, const std::string& name) {
  const std::string* n = Attr("name");
  if (tag == t && n && *n == name) return this;
  for (XmlNode& c : children) {
    if (XmlNode* f = c.FindNamed(t, name)) return f;
  }
  return nullptr;
}

namespace {

class Parser {
 public:
  Parser(const std::string& text, const std::string& what) : s_(text), what_(what) {}

  XmlNode Document() {
    SkipMisc();
    GRASPKIT_CHECK_DATA(Peek() == '<', what_, ": expected an element at offset ", i_);
    XmlNode root = Element();
    SkipMisc();
    GRASPKIT_CHECK_DATA(i_ >= s_.size(), what_, ": text after the root element at offset ", i_);
    return root;
  }

 private:
  char Peek(size_t k = 0) const { return i_ + k < s_.size() ? s_[i_ + k] : '\0'; }
  bool StartsWith(const char* p) const { return s_.compare(i_, std::char_traits<char>::length(p), p) == 0; }
  void SkipSpace() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  void SkipUntil(const char* end) {
    const size_t j = s_.find(end, i_);
    GRASPKIT_CHECK_DATA(j != std::string::npos, what_, ": unterminated construct at offset ", i_);
    i_ = j + std::char_traits<char>::length(end);
  }
  // Whitespace, comments, processing instructions, DOCTYPE.
  void SkipMisc() {
    for (;;) {
      SkipSpace();
      if (StartsWith("<!--")) {
        SkipUntil("-->");
      } else if (StartsWith("<?")) {
        SkipUntil("?>");
      } else if (StartsWith("<!")) {
        SkipUntil(">");
      } else {
        return;
      }
    }
  }
  std::string Name() {
    const size_t start = i_;
    while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_' ||
                              s_[i_] == '-' || s_[i_] == ':' || s_[i_] == '.')) {
      ++i_;
    }
    GRASPKIT_CHECK_DATA(i_ > start, what_, ": expected a name at offset ", start);
    return s_.substr(start, i_ - start);
  }
  XmlNode Element() {
    ++i_;  // '<'
    XmlNode node;
    node.tag = Name();
    for (;;) {
      SkipSpace();
      if (StartsWith("/>")) {
        i_ += 2;
        return node;
      }
      if (Peek() == '>') {
        ++i_;
        break;
      }
      std::string key = Name();
      SkipSpace();
      GRASPKIT_CHECK_DATA(Peek() == '=', what_, ": expected '=' after attribute ", key, " at offset ", i_);
      ++i_;
      SkipSpace();
      const char quote = Peek();
      GRASPKIT_CHECK_DATA(quote == '"' || quote == '\'', what_, ": expected a quoted value for ", key,
                          " at offset ", i_);
      const size_t end = s_.find(quote, i_ + 1);
      GRASPKIT_CHECK_DATA(end != std::string::npos, what_, ": unterminated value of ", key);
      node.attrs.emplace_back(std::move(key), s_.substr(i_ + 1, end - i_ - 1));
      i_ = end + 1;
    }
    for (;;) {
      // Character data is skipped.
      while (i_ < s_.size() && s_[i_] != '<') ++i_;
      GRASPKIT_CHECK_DATA(i_ < s_.size(), what_, ": element <", node.tag, "> is not closed");
      if (StartsWith("<!--")) {
        SkipUntil("-->");
      } else if (StartsWith("<![CDATA[")) {
        SkipUntil("]]>");
      } else if (StartsWith("</")) {
        i_ += 2;
        const std::string closing = Name();
        GRASPKIT_CHECK_DATA(closing == node.tag, what_, ": </", closing, "> closes <", node.tag,
                            "> at offset ", i_);
        SkipSpace();
        GRASPKIT_CHECK_DATA(Peek() == '>', what_, ": expected '>' at offset ", i_);
        ++i_;
        return node;
      } else {
        node.children.push_back(Element());
      }
    }
  }

  const std::string& s_;
  const std::string& what_;
  size_t i_ = 0;
};

void Write(const XmlNode& n, int indent, std::ostringstream& os) {
  const std::string pad(indent, ' ');
  os << pad << "<" << n.tag;
  for (const auto& [k, v] : n.attrs) os << " " << k << "=\"" << v << "\"";
  if (n.children.empty()) {
    os << "/>\n";
    return;
  }
  os << ">\n";
  for (const XmlNode& c : n.children) Write(c, indent + 2, os);
  os << pad << "</" << n.tag << ">\n";
}

}  // namespace

XmlNode ParseXml(const std::string& text, const std::string& what) { return Parser(text, what).Document(); }

std::string WriteXml(const XmlNode& node, int indent) {
  std::ostringstream os;
  Write(node, indent, os);
  return os.str();
}

}  // namespace graspkit::sim::internal
