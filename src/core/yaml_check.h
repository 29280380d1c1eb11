// Guard in front of cv::FileStorage for the YAML files coplanar reads
// (camera, marker set): OpenCV 4.6's YAML parser never returns on some
// malformed streams (found by fuzz/; kept in tests/data/fuzz-hangs/). Each
// hang seen so far holds a second document or directive: a `---` or `%`
// line after the content began, or text after `---`. Files coplanar,
// OpenCV and users write hold one document, so those are refused first.
#ifndef COPLANAR_SRC_CORE_YAML_CHECK_H_
#define COPLANAR_SRC_CORE_YAML_CHECK_H_

#include <string>

namespace coplanar {

// Throws InputError naming `path` when the file is YAML (not XML, JSON or
// gzip) and holds more than one document or a directive after the first
// line of content. A file that cannot be read is left to FileStorage.
void CheckSingleYamlDocument(const std::string& path);

}  // namespace coplanar

#endif  // COPLANAR_SRC_CORE_YAML_CHECK_H_
