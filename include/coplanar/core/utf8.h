// UTF-8 validity, for text that must be UTF-8 (JSON out, YAML in) while
// paths and files may hold any bytes.
#ifndef COPLANAR_CORE_UTF8_H_
#define COPLANAR_CORE_UTF8_H_

#include <cstddef>
#include <string>

namespace coplanar {

// Length of the valid UTF-8 sequence starting at text[i] (1 for ASCII, 0
// when the bytes there are not UTF-8: a stray continuation byte, an
// overlong form, a surrogate, beyond U+10FFFF, or cut by the end).
size_t Utf8Length(const std::string& text, size_t i);

}  // namespace coplanar

#endif  // COPLANAR_CORE_UTF8_H_
