// util::QuotePrefix (see quote.h).
#include "util/quote.h"

#include <cstdio>

namespace rockex::util {
namespace {
// The escaped form of byte `c` (quote.h).
std::string Escape(unsigned char c) {
  switch (c) {
    case '\'': return "\\'";
    case '\\': return "\\\\";
    case '\t': return "\\t";
    case '\n': return "\\n";
    case '\r': return "\\r";
    default: break;
  }
  if (c >= 0x20 && c < 0x7f) return std::string(1, static_cast<char>(c));
  char buf[5];
  std::snprintf(buf, sizeof buf, "\\x%02x", static_cast<unsigned>(c));
  return buf;
}
}  // namespace

std::string QuotePrefix(std::string_view text, std::size_t max_chars) {
  std::string body;
  std::size_t taken = 0;
  for (; taken < text.size(); ++taken) {
    const std::string e = Escape(static_cast<unsigned char>(text[taken]));
    if (body.size() + e.size() > max_chars) break;
    body += e;
  }
  std::string out = "'" + body + "'";
  if (taken < text.size()) out += "... (" + std::to_string(text.size()) + " bytes)";
  return out;
}

}  // namespace rockex::util
