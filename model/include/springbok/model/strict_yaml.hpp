#pragma once
// Strict YAML reading shared by every Springbok config (leg, take-off, landing,
// firmware): a typo must never be silently ignored, and every error names the
// file, line, column and key path, and what was expected.
//
// Use: open a document, read every value through `StrictNode`, then call
// `finish()`, which refuses any key that nobody read.
#include <array>
#include <cstddef>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace springbok::model {

/// A user-caused config error; `what()` is a one-line message
/// "file:line:col: key.path: expected ..., got ...".
class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string file, int line, int column, std::string key_path, const std::string& message);
  const std::string& file() const { return file_; }
  int line() const { return line_; }      ///< 1-based; 0 when unknown
  int column() const { return column_; }  ///< 1-based; 0 when unknown
  const std::string& key_path() const { return key_path_; }

 private:
  std::string file_;
  int line_;
  int column_;
  std::string key_path_;
};

/// What a number must satisfy besides being finite.
enum class Bound { kAny, kPositive, kNonNegative };

class StrictDocument;

/// A map or value inside a strict document; records which keys were read.
class StrictNode {
 public:
  StrictNode child(const std::string& key) const;           ///< required map
  bool has(const std::string& key) const;                   ///< present (and marks nothing)
  double number(const std::string& key, Bound bound = Bound::kAny) const;
  /// With a ceiling too: `bound` and at most `max` (a physical or hardware range, not
  /// just a sign: docs/config.md). The message names the range and the unit.
  double number(const std::string& key, Bound bound, double max, const std::string& unit) const;
  double number_in(const std::string& key, double lo, double hi) const;  ///< lo <= x <= hi
  int integer(const std::string& key, int lo, int hi) const;
  bool boolean(const std::string& key) const;
  std::string string(const std::string& key, const std::vector<std::string>& allowed = {}) const;
  /// A fixed-length sequence of finite numbers, e.g. `com_m: [x, z]`.
  template <std::size_t N>
  std::array<double, N> numbers(const std::string& key, Bound bound = Bound::kAny) const {
    std::array<double, N> out{};
    const std::vector<double> v = number_list(key, N, bound);
    for (std::size_t i = 0; i < N; ++i) out[i] = v[i];
    return out;
  }
  std::vector<double> number_list(const std::string& key, std::size_t expected_length, Bound bound) const;
  /// `[lower, upper]` with lower < upper (`strict`) or lower <= upper.
  std::array<double, 2> interval(const std::string& key, Bound bound = Bound::kAny, bool strict = true) const;

  /// Keys of this map, in file order (for maps whose keys are names, e.g. joints).
  std::vector<std::string> keys() const;

  /// Throws a ConfigError located at `key` (or at this node when the key is absent).
  [[noreturn]] void fail(const std::string& key, const std::string& expected) const;

  const std::string& path() const { return path_; }

 private:
  friend class StrictDocument;
  StrictNode(const StrictDocument* doc, YAML::Node node, std::string path) : doc_(doc), node_(node), path_(std::move(path)) {}
  YAML::Node value(const std::string& key) const;  ///< present and marked as read
  std::string join(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  const StrictDocument* doc_;
  YAML::Node node_;
  std::string path_;
};

/// One parsed YAML file (or string) and the record of which keys were read.
class StrictDocument {
 public:
  static StrictDocument from_file(const std::string& path);
  /// `name` stands in for the file name in messages. Refuses a key repeated in a map.
  static StrictDocument from_string(const std::string& text, const std::string& name);

  StrictNode root() const;
  /// Refuses the first key in the document that no reader asked for.
  void finish() const;
  const std::string& name() const { return name_; }

 private:
  friend class StrictNode;
  StrictDocument(YAML::Node root, std::string name) : root_(root), name_(std::move(name)), read_(std::make_shared<std::set<std::string>>()) {}
  void mark(const std::string& path) const { read_->insert(path); }
  void check_read(const YAML::Node& node, const std::string& path) const;

  YAML::Node root_;
  std::string name_;
  std::shared_ptr<std::set<std::string>> read_;
};

/// Reads `doc` with `reader`, then `finish()`es it: the one entry point every
/// typed config loader uses, so no loader can forget the unknown-key check.
template <class Reader>
auto read_strict(const StrictDocument& doc, Reader&& reader) {
  auto config = reader(doc.root());
  doc.finish();
  return config;
}

}  // namespace springbok::model
