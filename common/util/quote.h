// Quoting untrusted text (file contents, network strings, user input) in an
// error message: short, on one line, and with no byte that a terminal would
// act on, however long or binary the text is.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace rockex::util {

// Default length of a quoted prefix: long enough for a dataset header, short
// enough that a message quoting it stays well under one terminal line or two.
inline constexpr std::size_t kQuoteMaxChars = 60;

// `text` between single quotes, escaped: printable ASCII (0x20-0x7e) is kept,
// except that `'` and `\` are written `\'` and `\\`; tab, newline and
// carriage return are `\t`, `\n`, `\r`; every other byte (control bytes,
// DEL, and any byte >= 0x80, so UTF-8 too) is `\xNN`. At most `max_chars`
// characters of escaped text appear between the quotes (an escape is never
// cut in half); when that is not all of `text`, the quote is followed by
// `... (N bytes)` with N = text.size(). So the result is at most
// max_chars + 2 + 32 characters long. Precondition: none (max_chars = 0
// gives `''... (N bytes)` for a non-empty text).
std::string QuotePrefix(std::string_view text, std::size_t max_chars = kQuoteMaxChars);

}  // namespace rockex::util
