#include "yaml_check.h"

#include <fstream>

#include "coplanar/core/error.h"
#include "coplanar/core/utf8.h"

namespace coplanar {

void CheckSingleYamlDocument(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return;
  std::string line;
  bool content_began = false, document_started = false, first_text = true;
  for (int number = 1; std::getline(in, line); ++number) {
    // YAML is printable UTF-8 (tab, CR, LF the only controls); OpenCV's
    // parser hangs on some stray bytes.
    for (size_t i = 0; i < line.size();) {
      const unsigned char c = line[i];
      const size_t n = Utf8Length(line, i);
      if (n == 0 || c == 0x7f || (c < 0x20 && c != '\t' && c != '\r')) {
        if (number == 1 && i < 2 && c == 0x1f) return;  // gzip
        ThrowInputError(path, "byte " + std::to_string(c) + " at line " +
                                  std::to_string(number) +
                                  ": a YAML file is printable UTF-8 text");
      }
      i += n;
    }
    const size_t start = line.find_first_not_of(" \t\r");
    if (start == std::string::npos || line[start] == '#') continue;
    if (first_text) {
      first_text = false;
      // XML and JSON FileStorage files have their own parsers.
      if (line[start] == '<' || line[start] == '{') return;
    }
    const std::string where = " (line " + std::to_string(number) + ")";
    if (line[0] == '%') {
      if (content_began || document_started) {
        ThrowInputError(path, "a YAML directive after the document began" +
                                  where + ": one document per file");
      }
      continue;
    }
    if (line.compare(0, 3, "---") == 0) {
      if (content_began || document_started) {
        ThrowInputError(
            path, "a second YAML document" + where + ": one document per file");
      }
      if (line.find_first_not_of(" \t\r", 3) != std::string::npos) {
        ThrowInputError(path, "text after '---'" + where +
                                  ": put the document on the next line");
      }
      document_started = true;
      continue;
    }
    content_began = true;
  }
}

}  // namespace coplanar
