#include "yaml_check.h"

#include <fstream>

#include "coplanar/core/error.h"

namespace coplanar {

void CheckSingleYamlDocument(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return;
  std::string line;
  bool content_began = false, document_started = false, first_text = true;
  for (int number = 1; std::getline(in, line); ++number) {
    const size_t start = line.find_first_not_of(" \t\r");
    if (start == std::string::npos || line[start] == '#') continue;
    if (first_text) {
      first_text = false;
      // XML, JSON and gzipped FileStorage files have their own parsers.
      const char c = line[start];
      if (c == '<' || c == '{' || (line.size() > 1 && line[0] == '\x1f' &&
                                   line[1] == '\x8b')) {
        return;
      }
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
        ThrowInputError(path, "a second YAML document" + where +
                                  ": one document per file");
      }
      const size_t rest = line.find_first_not_of(" \t\r", 3);
      if (rest != std::string::npos && line[rest] != '#') {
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
