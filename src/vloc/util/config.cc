#include "vloc/util/config.h"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace vloc {
namespace internal {

struct ConfigLeaf {
  std::vector<std::string> values;  // exactly one for a scalar
  bool is_list = false;
  int line = 0;  // 1-based
};

struct ConfigState {
  std::string name;
  std::map<std::string, ConfigLeaf> leaves;
  std::set<std::string> used;
  Status first_error;
};

}  // namespace internal

namespace {

using internal::ConfigLeaf;
using internal::ConfigState;

std::string Where(const std::string& name, int line) {
  return line > 0 ? name + ":" + std::to_string(line) : name;
}

// Flattens `node` into dotted leaves; fails on shapes a config does not have.
Status Flatten(const YAML::Node& node, const std::string& prefix, ConfigState* state) {
  const int line = node.Mark().line + 1;
  const std::string where = Where(state->name, line);
  switch (node.Type()) {
    case YAML::NodeType::Map:
      for (const auto& entry : node) {
        if (!entry.first.IsScalar()) {
          return ParseError(where + ": map keys must be plain names");
        }
        const std::string name = entry.first.Scalar();
        if (name.empty() || name.find('.') != std::string::npos) {
          return ParseError(where + ": key '" + name + "' must be a non-empty name without '.'");
        }
        const std::string key = prefix.empty() ? name : prefix + "." + name;
        if (state->leaves.count(key) != 0) {
          return ParseError(where + ": " + key + ": given twice");
        }
        VLOC_RETURN_IF_ERROR(Flatten(entry.second, key, state));
      }
      return Status::Ok();
    case YAML::NodeType::Scalar:
      state->leaves[prefix] = ConfigLeaf{{node.Scalar()}, false, line};
      return Status::Ok();
    case YAML::NodeType::Sequence: {
      ConfigLeaf leaf{{}, true, line};
      for (const auto& item : node) {
        if (!item.IsScalar()) {
          return ParseError(where + ": " + prefix + ": lists may hold only numbers or words");
        }
        leaf.values.push_back(item.Scalar());
      }
      state->leaves[prefix] = std::move(leaf);
      return Status::Ok();
    }
    case YAML::NodeType::Null:
      if (prefix.empty()) return Status::Ok();  // an empty file
      return ParseError(where + ": " + prefix + ": has no value");
    case YAML::NodeType::Undefined:
      break;
  }
  return ParseError(where + ": unreadable YAML node");
}

bool ParseNumber(const std::string& text, double* value) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const double parsed = std::strtod(text.c_str(), &end);
  if (errno != 0 || end != text.c_str() + text.size() || !std::isfinite(parsed)) return false;
  *value = parsed;
  return true;
}

}  // namespace

ConfigFile::ConfigFile() : state_(std::make_shared<ConfigState>()) { state_->name = "config"; }

Result<ConfigFile> ConfigFile::Load(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFound(path + ": cannot open the config file");
  std::stringstream text;
  text << in.rdbuf();
  if (in.bad()) return DataLoss(path + ": read error");
  return Parse(text.str(), path);
}

Result<ConfigFile> ConfigFile::Parse(const std::string& text, const std::string& name) {
  ConfigFile config;
  config.state_->name = name;
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return ParseError(Where(name, e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  if (!root.IsMap() && !root.IsNull()) {
    return ParseError(name + ": a config file must be a map of names to values");
  }
  VLOC_RETURN_IF_ERROR(Flatten(root, "", config.state_.get()));
  return config;
}

ConfigSection ConfigFile::Section(const std::string& prefix) { return {state_, prefix}; }

bool ConfigFile::Has(const std::string& key) const { return state_->leaves.count(key) != 0; }

std::vector<std::string> ConfigFile::Keys() const {
  std::vector<std::string> keys;
  for (const auto& [key, leaf] : state_->leaves) keys.push_back(key);
  return keys;
}

Status ConfigFile::Finish() const {
  if (!state_->first_error.ok()) return state_->first_error;
  for (const auto& [key, leaf] : state_->leaves) {
    if (state_->used.count(key) == 0) {
      return InvalidArgument(Where(state_->name, leaf.line) + ": " + key +
                             ": unknown option (misspelt, or not used by this command)");
    }
  }
  return Status::Ok();
}

std::string ConfigSection::Key(const std::string& key) const {
  return prefix_.empty() ? key : prefix_ + "." + key;
}

ConfigSection ConfigSection::Section(const std::string& name) const { return {state_, Key(name)}; }

void ConfigSection::Fail(const std::string& key, const std::string& problem) {
  if (!state_->first_error.ok()) return;
  const auto it = state_->leaves.find(key);
  const int line = it == state_->leaves.end() ? 0 : it->second.line;
  state_->first_error = InvalidArgument(Where(state_->name, line) + ": " + key + ": " + problem);
}

const std::string* ConfigSection::Scalar(const std::string& key) {
  const std::string full = Key(key);
  const auto it = state_->leaves.find(full);
  if (it == state_->leaves.end()) return nullptr;
  state_->used.insert(full);
  if (it->second.is_list) {
    Fail(full, "expected a single value, got a list");
    return nullptr;
  }
  return &it->second.values.front();
}

bool ConfigSection::Read(const std::string& key, double* value) {
  const std::string* text = Scalar(key);
  if (text == nullptr) return false;
  if (!ParseNumber(*text, value)) {
    Fail(Key(key), "expected a number, got '" + *text + "'");
    return false;
  }
  return true;
}

bool ConfigSection::Read(const std::string& key, float* value) {
  double parsed = *value;
  if (!Read(key, &parsed)) return false;
  // A double beyond float's range would become infinity.
  if (std::abs(parsed) > std::numeric_limits<float>::max()) {
    Fail(Key(key), "expected a number within float's range, got " + *Scalar(key));
    return false;
  }
  *value = static_cast<float>(parsed);
  return true;
}

bool ConfigSection::Read(const std::string& key, int* value) {
  const std::string* text = Scalar(key);
  if (text == nullptr) return false;
  double parsed = 0.0;
  if (!ParseNumber(*text, &parsed) || parsed != std::floor(parsed) || std::abs(parsed) > 2.0e9) {
    Fail(Key(key), "expected an integer, got '" + *text + "'");
    return false;
  }
  *value = static_cast<int>(parsed);
  return true;
}

bool ConfigSection::Read(const std::string& key, bool* value) {
  const std::string* text = Scalar(key);
  if (text == nullptr) return false;
  if (*text == "true" || *text == "yes" || *text == "on") {
    *value = true;
  } else if (*text == "false" || *text == "no" || *text == "off") {
    *value = false;
  } else {
    Fail(Key(key), "expected true or false, got '" + *text + "'");
    return false;
  }
  return true;
}

bool ConfigSection::Read(const std::string& key, std::string* value) {
  const std::string* text = Scalar(key);
  if (text == nullptr) return false;
  *value = *text;
  return true;
}

bool ConfigSection::Read(const std::string& key, std::vector<double>* values) {
  const std::string full = Key(key);
  const auto it = state_->leaves.find(full);
  if (it == state_->leaves.end()) return false;
  state_->used.insert(full);
  std::vector<double> parsed;
  for (const std::string& text : it->second.values) {
    double number = 0.0;
    if (!ParseNumber(text, &number)) {
      Fail(full, "expected a list of numbers, got '" + text + "'");
      return false;
    }
    parsed.push_back(number);
  }
  *values = std::move(parsed);
  return true;
}

bool ConfigSection::Read(const std::string& key, size_t* value) {
  const std::string* text = Scalar(key);
  if (text == nullptr) return false;
  double parsed = 0.0;
  if (!ParseNumber(*text, &parsed) || parsed != std::floor(parsed) || parsed < 0.0 ||
      parsed > 9.0e15) {
    Fail(Key(key), "expected a non-negative integer, got '" + *text + "'");
    return false;
  }
  *value = static_cast<size_t>(parsed);
  return true;
}

bool ConfigSection::Read(const std::string& key, unsigned* value) {
  size_t parsed = *value;
  if (!Read(key, &parsed)) return false;
  if (parsed > std::numeric_limits<unsigned>::max()) {
    Fail(Key(key), "expected an integer below 2^32, got " + std::to_string(parsed));
    return false;
  }
  *value = static_cast<unsigned>(parsed);
  return true;
}

bool ConfigSection::ReadChoice(const std::string& key, const std::vector<std::string>& names,
                               size_t* index) {
  const std::string* text = Scalar(key);
  if (text == nullptr) return false;
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == *text) {
      *index = i;
      return true;
    }
  }
  std::string list;
  for (size_t i = 0; i < names.size(); ++i) {
    list += (i == 0 ? "" : (i + 1 == names.size() ? " or " : ", ")) + names[i];
  }
  Fail(Key(key), "expected " + list + ", got '" + *text + "'");
  return false;
}

namespace {

// The shortest text that reads back as the same value: decimals where they are short enough
// ("20", "0.02", "0.00001"), else the exponent form with a point in the mantissa ("1.0e-09"),
// which YAML reads as a number.
template <typename T>
std::string ShortestNumber(T value) {
  char text[400];
  const double magnitude = std::abs(static_cast<double>(value));
  if (magnitude == 0.0 || (magnitude >= 1e-6 && magnitude < 1e15)) {
    for (int decimals = 0; decimals <= 24; ++decimals) {
      std::snprintf(text, sizeof(text), "%.*f", decimals, static_cast<double>(value));
      if (static_cast<T>(std::strtod(text, nullptr)) == value) return text;
    }
  }
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(text, sizeof(text), "%.*e", digits, static_cast<double>(value));
    if (static_cast<T>(std::strtod(text, nullptr)) == value) break;
  }
  return text;
}

}  // namespace

void ConfigFieldWriter::Field(const std::string& key, const double* value) {
  entries_.emplace_back(key, ShortestNumber(*value));
}
void ConfigFieldWriter::Field(const std::string& key, const float* value) {
  entries_.emplace_back(key, ShortestNumber(*value));
}
void ConfigFieldWriter::Field(const std::string& key, const int* value) {
  entries_.emplace_back(key, std::to_string(*value));
}
void ConfigFieldWriter::Field(const std::string& key, const size_t* value) {
  entries_.emplace_back(key, std::to_string(*value));
}
void ConfigFieldWriter::Field(const std::string& key, const unsigned* value) {
  entries_.emplace_back(key, std::to_string(*value));
}
void ConfigFieldWriter::Field(const std::string& key, const bool* value) {
  entries_.emplace_back(key, *value ? "true" : "false");
}
void ConfigFieldWriter::Field(const std::string& key, const std::string* value) {
  std::string quoted = "\"";
  for (const char c : *value) {
    if (c == '"' || c == '\\') quoted += '\\';
    quoted += c;
  }
  entries_.emplace_back(key, quoted + "\"");
}

std::string ConfigFieldWriter::Yaml(const std::string& header) const {
  std::string yaml = header;
  std::vector<std::string> open;  // the sections of the previous key
  for (const auto& [key, text] : entries_) {
    std::vector<std::string> parts;
    for (size_t start = 0;;) {
      const size_t dot = key.find('.', start);
      parts.push_back(key.substr(start, dot - start));
      if (dot == std::string::npos) break;
      start = dot + 1;
    }
    size_t common = 0;
    while (common < open.size() && common + 1 < parts.size() && open[common] == parts[common]) {
      ++common;
    }
    for (size_t depth = common; depth + 1 < parts.size(); ++depth) {
      yaml += std::string(2 * depth, ' ') + parts[depth] + ":\n";
    }
    yaml += std::string(2 * (parts.size() - 1), ' ') + parts.back() + ": " + text + "\n";
    open.assign(parts.begin(), parts.end() - 1);
  }
  return yaml;
}

}  // namespace vloc
