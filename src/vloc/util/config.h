#pragma once

// Configuration files: a YAML file (`--config FILE`) read into a command's options structs.
//
// The file is a tree of maps whose leaves are scalars or lists of scalars, e.g.
//
//   tracker:
//     max_iterations: 10
//     huber_px: 2.5
//   keyframes: {min_frames: 2}
//
// Leaves are addressed by dotted keys ("tracker.huber_px"). Reading a key that the file does not
// contain leaves the option at its default, so a config only lists what it changes. Every error
// is one line naming the file, the line and the key: "odom.yaml:3: tracker.huber_px: expected a
// number, got 'abc'". Keys that no option reads are errors too (CheckAllKeysUsed), so that a typo
// does not silently fall back to a default.
//
// Usage:
//   VLOC_ASSIGN_OR_RETURN(ConfigFile config, ConfigFile::Load(path));
//   ConfigSection tracker = config.Section("tracker");
//   tracker.Read("huber_px", &options.huber_px);
//   tracker.Read("max_iterations", &options.max_iterations);
//   VLOC_RETURN_IF_ERROR(config.Finish());  // first read error, else the first unknown key

#include <cstddef>
#include <memory>
#include <utility>
#include <string>
#include <vector>

#include "vloc/util/status.h"

namespace vloc {

namespace internal {
struct ConfigState;
}

class ConfigSection;

class ConfigFile {
 public:
  // An empty configuration: every read keeps the default.
  ConfigFile();
  // Parses `path`. NotFound when it cannot be opened, ParseError for malformed YAML or a tree
  // that is not maps of scalars and scalar lists.
  static Result<ConfigFile> Load(const std::string& path);
  // Parses YAML text; `name` stands for the file in messages.
  static Result<ConfigFile> Parse(const std::string& text, const std::string& name);

  // A view of the keys under `prefix` ("" for the top level, "a.b" for nested maps).
  ConfigSection Section(const std::string& prefix);

  bool Has(const std::string& key) const;
  // Every dotted key in the file, sorted.
  std::vector<std::string> Keys() const;

  // The first error of any read so far; else an error for the first key no read has asked for;
  // else OK.
  Status Finish() const;

 private:
  std::shared_ptr<internal::ConfigState> state_;  // shared with the sections handed out
};

// Typed reads of one section. Each Read leaves *value unchanged when the key is absent and
// records an error in the file (see ConfigFile::Finish) when the value does not parse; it returns
// whether the key was present and valid.
class ConfigSection {
 public:
  bool Read(const std::string& key, double* value);
  bool Read(const std::string& key, float* value);
  bool Read(const std::string& key, int* value);
  bool Read(const std::string& key, bool* value);
  bool Read(const std::string& key, std::string* value);
  bool Read(const std::string& key, std::vector<double>* values);
  // Non-negative integers.
  bool Read(const std::string& key, size_t* value);
  bool Read(const std::string& key, unsigned* value);
  // One of `names` (an error lists them); *index is its position.
  bool ReadChoice(const std::string& key, const std::vector<std::string>& names, size_t* index);

  ConfigSection Section(const std::string& name) const;

 private:
  friend class ConfigFile;
  ConfigSection(std::shared_ptr<internal::ConfigState> state, std::string prefix)
      : state_(std::move(state)), prefix_(std::move(prefix)) {}
  std::string Key(const std::string& key) const;
  // The scalar at `key`, or null (absent, or a list: then an error is recorded).
  const std::string* Scalar(const std::string& key);
  void Fail(const std::string& key, const std::string& problem);

  std::shared_ptr<internal::ConfigState> state_;
  std::string prefix_;
};

// One list of an options struct's keys serves reading it and writing it, so that the file format,
// `--dump-config` and the shipped configs cannot drift apart:
//
//   template <typename Fields>
//   void FooFields(Fields& fields, FooOptions& o) {
//     fields.Field("tracker.huber_px", &o.huber_px);
//     fields.Choice("stereo.method", &o.method, {{"patch", Method::kPatch}, {"descriptor", ...}});
//   }
//
// ConfigFieldReader and ConfigFieldWriter are the two `Fields`. Keys are dotted; the fields of one
// section must be listed together (the writer nests them in the order given).
class ConfigFieldReader {
 public:
  explicit ConfigFieldReader(ConfigFile& file) : top_(file.Section("")) {}
  template <typename T>
  void Field(const std::string& key, T* value) {
    top_.Read(key, value);
  }
  template <typename E>
  void Choice(const std::string& key, E* value,
              const std::vector<std::pair<std::string, E>>& names) {
    std::vector<std::string> texts;
    for (const auto& [text, option] : names) texts.push_back(text);
    size_t index = 0;
    if (top_.ReadChoice(key, texts, &index)) *value = names[index].second;
  }

 private:
  ConfigSection top_;
};

class ConfigFieldWriter {
 public:
  void Field(const std::string& key, const double* value);
  void Field(const std::string& key, const float* value);
  void Field(const std::string& key, const int* value);
  void Field(const std::string& key, const size_t* value);
  void Field(const std::string& key, const unsigned* value);
  void Field(const std::string& key, const bool* value);
  void Field(const std::string& key, const std::string* value);
  template <typename E>
  void Choice(const std::string& key, const E* value,
              const std::vector<std::pair<std::string, E>>& names) {
    for (const auto& [text, option] : names) {
      if (option == *value) entries_.emplace_back(key, text);
    }
  }

  // Every field as "dotted.key" and its text, in the order written.
  const std::vector<std::pair<std::string, std::string>>& entries() const { return entries_; }
  // The fields as a YAML tree, sections nested, one key a line; `header` (comment lines) first.
  std::string Yaml(const std::string& header = "") const;

 private:
  std::vector<std::pair<std::string, std::string>> entries_;
};

}  // namespace vloc
