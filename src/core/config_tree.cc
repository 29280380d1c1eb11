#include "config_tree.h"

#include <yaml.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <opencv2/core.hpp>
#include <sstream>

#include "coplanar/core/error.h"

namespace coplanar {

namespace {

// A camera or marker-set file is a few kilobytes; these bound what a hostile
// file can make the reader allocate or recurse into.
constexpr std::streamoff kMaxFileBytes = 16 << 20;
constexpr int kMaxDepth = 64;

const ConfigNode& MissingNode() {
  static const ConfigNode missing;
  return missing;
}

std::string AtLine(size_t zero_based_line) {
  return " (line " + std::to_string(zero_based_line + 1) + ")";
}

// libyaml events to a tree. One frame per open collection; a map's frame
// holds the key read last until its value is complete.
class TreeBuilder {
 public:
  explicit TreeBuilder(const std::string& path) : path_(path) {}

  ConfigNode Parse(const std::string& text) {
    yaml_parser_t parser;
    if (!yaml_parser_initialize(&parser)) {
      throw std::runtime_error("libyaml: out of memory");
    }
    std::unique_ptr<yaml_parser_t, void (*)(yaml_parser_t*)> guard(
        &parser, yaml_parser_delete);
    yaml_parser_set_input_string(
        &parser, reinterpret_cast<const unsigned char*>(text.data()),
        text.size());
    for (bool done = false; !done;) {
      yaml_event_t event;
      if (!yaml_parser_parse(&parser, &event)) {
        ThrowInputError(path_, std::string("not valid YAML: ") +
                                   (parser.problem ? parser.problem : "error") +
                                   AtLine(parser.problem_mark.line));
      }
      std::unique_ptr<yaml_event_t, void (*)(yaml_event_t*)> event_guard(
          &event, yaml_event_delete);
      done = Handle(event);
    }
    if (!have_root_) ThrowInputError(path_, "the file holds no YAML document");
    return std::move(root_);
  }

 private:
  struct Frame {
    ConfigNode node;
    bool have_key = false;
    std::string key;
  };

  // Returns true at the end of the stream.
  bool Handle(const yaml_event_t& event) {
    const size_t line = event.start_mark.line;
    switch (event.type) {
      case YAML_STREAM_END_EVENT:
        return true;
      case YAML_DOCUMENT_START_EVENT:
        if (documents_++ > 0) {
          ThrowInputError(path_, "a second YAML document" + AtLine(line) +
                                     ": one document per file");
        }
        return false;
      case YAML_ALIAS_EVENT:
        ThrowInputError(path_, "a YAML alias" + AtLine(line) +
                                   ": aliases are not supported");
      case YAML_SCALAR_EVENT: {
        ConfigNode node;
        node.kind = ConfigNode::Kind::kScalar;
        node.text.assign(reinterpret_cast<const char*>(event.data.scalar.value),
                         event.data.scalar.length);
        node.quoted = event.data.scalar.style != YAML_PLAIN_SCALAR_STYLE;
        node.line = static_cast<int>(line) + 1;
        Attach(std::move(node), line);
        return false;
      }
      case YAML_SEQUENCE_START_EVENT:
      case YAML_MAPPING_START_EVENT: {
        if (static_cast<int>(stack_.size()) >= kMaxDepth) {
          ThrowInputError(path_, "nested more than " +
                                     std::to_string(kMaxDepth) + " levels" +
                                     AtLine(line));
        }
        Frame frame;
        frame.node.kind = event.type == YAML_MAPPING_START_EVENT
                              ? ConfigNode::Kind::kMap
                              : ConfigNode::Kind::kSequence;
        frame.node.line = static_cast<int>(line) + 1;
        stack_.push_back(std::move(frame));
        return false;
      }
      case YAML_SEQUENCE_END_EVENT:
      case YAML_MAPPING_END_EVENT: {
        ConfigNode node = std::move(stack_.back().node);
        stack_.pop_back();
        Attach(std::move(node), line);
        return false;
      }
      default:  // stream start, document end
        return false;
    }
  }

  void Attach(ConfigNode node, size_t line) {
    if (stack_.empty()) {
      root_ = std::move(node);
      have_root_ = true;
      return;
    }
    Frame& parent = stack_.back();
    if (parent.node.IsSequence()) {
      parent.node.items.push_back(std::move(node));
    } else if (!parent.have_key) {
      if (!node.IsScalar()) {
        ThrowInputError(path_, "a key that is not a name" + AtLine(line));
      }
      if (!parent.node[node.text].Missing()) {
        ThrowInputError(path_,
                        "key '" + node.text + "' appears twice" + AtLine(line));
      }
      parent.key = std::move(node.text);
      parent.have_key = true;
    } else {
      parent.node.entries.emplace_back(std::move(parent.key), std::move(node));
      parent.have_key = false;
    }
  }

  const std::string& path_;
  std::vector<Frame> stack_;
  ConfigNode root_;
  bool have_root_ = false;
  int documents_ = 0;
};

std::string NumberText(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

ConfigNode FromFileNode(const cv::FileNode& n, int depth,
                        const std::string& path) {
  if (depth > kMaxDepth) {
    ThrowInputError(
        path, "nested more than " + std::to_string(kMaxDepth) + " levels");
  }
  ConfigNode out;
  if (n.isMap()) {
    out.kind = ConfigNode::Kind::kMap;
    for (const std::string& key : n.keys()) {
      out.entries.emplace_back(key, FromFileNode(n[key], depth + 1, path));
    }
  } else if (n.isSeq()) {
    out.kind = ConfigNode::Kind::kSequence;
    for (const cv::FileNode& item : n) {
      out.items.push_back(FromFileNode(item, depth + 1, path));
    }
  } else if (n.isInt()) {
    out.kind = ConfigNode::Kind::kScalar;
    out.text = std::to_string(static_cast<int>(n));
  } else if (n.isReal()) {
    out.kind = ConfigNode::Kind::kScalar;
    out.text = NumberText(n.real());
  } else if (n.isString()) {
    out.kind = ConfigNode::Kind::kScalar;
    out.text = n.string();
    out.quoted = true;
  }
  return out;
}

// OpenCV's XML FileStorage (its calibration sample writes XML by default).
ConfigNode ReadXml(const std::string& path, const std::string& text) {
  try {
    cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    if (!fs.isOpened()) ThrowInputError(path, "not a readable XML file");
    return FromFileNode(fs.root(), 0, path);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception&) {  // cv::Exception, std::length_error
    ThrowInputError(path, "not a readable OpenCV FileStorage XML file");
  }
}

}  // namespace

bool ConfigNode::IsNumber() const {
  if (!IsScalar() || quoted || text.empty()) return false;
  size_t i = (text[0] == '-' || text[0] == '+') ? 1 : 0;
  const std::string rest = text.substr(i);
  if (rest == ".inf" || rest == ".Inf" || rest == ".INF") return true;
  if (i == 0 && (text == ".nan" || text == ".NaN" || text == ".NAN")) {
    return true;
  }
  // [digits][.digits] with at least one digit, then an optional exponent.
  int digits = 0;
  while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])))
    ++i, ++digits;
  if (i < text.size() && text[i] == '.') {
    ++i;
    while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])))
      ++i, ++digits;
  }
  if (digits == 0) return false;
  if (i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
    ++i;
    if (i < text.size() && (text[i] == '-' || text[i] == '+')) ++i;
    int exponent_digits = 0;
    while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])))
      ++i, ++exponent_digits;
    if (exponent_digits == 0) return false;
  }
  return i == text.size();
}

double ConfigNode::Number() const {
  if (!IsNumber()) return NAN;
  const bool negative = text[0] == '-';
  const size_t sign = (text[0] == '-' || text[0] == '+') ? 1 : 0;
  if (text.compare(sign, 2, ".i") == 0 || text.compare(sign, 2, ".I") == 0) {
    return negative ? -INFINITY : INFINITY;
  }
  if (text[0] == '.' && (text[1] == 'n' || text[1] == 'N')) return NAN;
  std::istringstream in(text);
  in.imbue(std::locale::classic());
  double v = NAN;
  in >> v;
  // Out of double's range: istream fails; the value is still a number.
  if (in.fail()) {
    const size_t e = text.find_first_of("eE");
    const bool tiny = e != std::string::npos && text[e + 1] == '-';
    return tiny ? 0.0 : (negative ? -INFINITY : INFINITY);
  }
  return v;
}

const ConfigNode& ConfigNode::operator[](const std::string& key) const {
  if (!IsMap()) return MissingNode();
  for (const auto& [name, value] : entries) {
    if (name == key) return value;
  }
  return MissingNode();
}

ConfigNode ReadConfigFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowInputError(path, "cannot open the file");
  std::string text;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    text.append(buffer, static_cast<size_t>(in.gcount()));
    if (static_cast<std::streamoff>(text.size()) > kMaxFileBytes) {
      ThrowInputError(path, "larger than " +
                                std::to_string(kMaxFileBytes >> 20) +
                                " MiB: not a configuration file");
    }
  }
  if (in.bad()) ThrowInputError(path, "cannot read the file");
  const size_t start = text.find_first_not_of(" \t\r\n");
  if (start == std::string::npos) ThrowInputError(path, "the file is empty");
  ConfigNode root;
  if (text[start] == '<') {
    root = ReadXml(path, text);
  } else {
    // OpenCV writes "%YAML:1.0", which is not YAML's "%YAML 1.1" directive:
    // read as a comment (the line count stays).
    if (text.compare(0, 6, "%YAML:") == 0) text[0] = '#';
    root = TreeBuilder(path).Parse(text);
  }
  if (!root.IsMap()) {
    ThrowInputError(path, "the document is not a map of 'key: value' entries");
  }
  return root;
}

}  // namespace coplanar
