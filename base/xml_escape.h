// XML 1.0 escaping, shared by every writer of XML text (SVG plots, JUnit reports). Standard
// library only, like everything in base/.
#pragma once

#include <string>
#include <string_view>

namespace sortie {

// `text` escaped for XML 1.0 element content and attribute values (SVG plots, JUnit reports):
// & < > " as entities; control characters other than tab and newline, which XML 1.0 does not
// allow, as '?'.
inline std::string XmlEscape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n') {
          out += '?';
        } else {
          out += c;
        }
    }
  }
  return out;
}

}  // namespace sortie
