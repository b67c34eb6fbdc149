#include "springbok/model/strict_yaml.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <sys/stat.h>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

namespace springbok::model {

namespace {

std::string location(const std::string& file, int line, int column) {
  std::ostringstream os;
  os << file;
  if (line > 0) os << ":" << line << ":" << column;
  return os.str();
}

// yaml-cpp marks are 0-based; a node built in memory has -1.
int one_based(int mark) { return mark >= 0 ? mark + 1 : 0; }

std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null: return "nothing";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Map: return "a map";
    case YAML::NodeType::Scalar: return "'" + node.Scalar() + "'";
    default: return "an undefined value";
  }
}

std::string format_number(double x) {
  std::ostringstream os;
  os.precision(10);
  os << x;
  return os.str();
}

// Refuses, everywhere in the document, a key that is not a plain string (a list or a map
// as a key, or none: no reader can name it) and a key repeated in one map (yaml-cpp
// keeps both entries and node[key] returns the first, so a second value would be
// silently ignored). After this every key's Scalar() is its name.
void check_keys(const YAML::Node& node, const std::string& file, const std::string& path) {
  if (node.IsSequence())
    for (std::size_t i = 0; i < node.size(); ++i) check_keys(node[i], file, path + "[" + std::to_string(i) + "]");
  if (!node.IsMap()) return;
  std::map<std::string, int> first_line;
  for (const auto& kv : node) {
    const YAML::Mark m = kv.first.Mark();
    if (!kv.first.IsScalar())
      throw ConfigError(file, one_based(m.line), one_based(m.column), path, "a key must be a plain string, got " + describe(kv.first));
    const std::string key = kv.first.Scalar();
    const std::string child = path.empty() ? key : path + "." + key;
    const auto [it, inserted] = first_line.emplace(key, one_based(m.line));
    if (!inserted)
      throw ConfigError(file, one_based(m.line), one_based(m.column), child,
                        "duplicate key (first at line " + std::to_string(it->second) + ")");
    check_keys(kv.second, file, child);
  }
}

// A config is a few kilobytes of hand-written YAML (the largest shipped one is under
// 10 kB): far past that it is not a config (`--config /dev/zero` read over 1 GB).
constexpr std::size_t kMaxConfigBytes = 1 << 20;
// Nodes of one document, counted as the parser emits them (a few hundred in the
// shipped configs); with no aliases that is also what the key checks visit.
constexpr std::size_t kMaxConfigNodes = 100000;

// Refuses anchors and aliases, and documents of more than kMaxConfigNodes nodes, from
// the parser's events, before any tree is built. An alias shares its anchor's node, so
// nested aliases make a tree that grows about tenfold per level (a 3.5 KB file kept the
// key checks busy for minutes); no Springbok config needs them, and a value written
// out in full is the one the reader sees.
class AliasAndSizeCheck final : public YAML::EventHandler {
 public:
  explicit AliasAndSizeCheck(const std::string& file) : file_(file) {}
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t a) override { node(m, a); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { refuse(m, "an alias (*name)"); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t a,
                const std::string&) override {
    node(m, a);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t a,
                       YAML::EmitterStyle::value) override {
    node(m, a);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t a,
                  YAML::EmitterStyle::value) override {
    node(m, a);
  }
  void OnMapEnd() override {}

 private:
  void node(const YAML::Mark& m, YAML::anchor_t anchor) {
    if (anchor != YAML::NullAnchor) refuse(m, "an anchor (&name)");
    if (++nodes_ > kMaxConfigNodes)
      throw ConfigError(
          file_, one_based(m.line), one_based(m.column), "",
          "expected at most " + std::to_string(kMaxConfigNodes) + " YAML nodes in a config");
  }
  [[noreturn]] void refuse(const YAML::Mark& m, const std::string& what) {
    throw ConfigError(
        file_, one_based(m.line), one_based(m.column), "",
        "expected plain YAML without anchors or aliases, got " + what + "; write the value out");
  }
  const std::string& file_;
  std::size_t nodes_ = 0;
};

}  // namespace

ConfigError::ConfigError(std::string file, int line, int column, std::string key_path, const std::string& message)
    : std::runtime_error(location(file, line, column) + ": " + (key_path.empty() ? std::string() : key_path + ": ") + message),
      file_(std::move(file)),
      line_(line),
      column_(column),
      key_path_(std::move(key_path)) {}

StrictDocument StrictDocument::from_file(const std::string& path) {
  struct stat st{};
  if (stat(path.c_str(), &st) != 0) throw ConfigError(path, 0, 0, "", "cannot open config file: no such file");
  if (S_ISDIR(st.st_mode)) throw ConfigError(path, 0, 0, "", "expected a YAML file, got a directory");
  // A device or a pipe (/dev/zero, /dev/stdin) has no end a reader can rely on.
  if (!S_ISREG(st.st_mode))
    throw ConfigError(path, 0, 0, "", "expected a regular YAML file, got a device, pipe or socket");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path, 0, 0, "", "cannot open config file for reading");
  // At most one byte past the cap, whatever stat said (a file may grow while read).
  std::string text(kMaxConfigBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxConfigBytes)
    throw ConfigError(
        path, 0, 0, "",
        "expected a config file of at most " + std::to_string(kMaxConfigBytes) + " bytes");
  return from_string(text, path);
}

StrictDocument StrictDocument::from_string(const std::string& text, const std::string& name) {
  if (text.size() > kMaxConfigBytes)
    throw ConfigError(name, 0, 0, "",
                      "expected a config of at most " + std::to_string(kMaxConfigBytes) +
                          " bytes, got " + std::to_string(text.size()));
  YAML::Node root;
  try {
    std::istringstream events(text);
    YAML::Parser parser(events);
    AliasAndSizeCheck check(name);
    parser.HandleNextDocument(check);
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(name, one_based(e.mark.line), one_based(e.mark.column), "", "YAML syntax error: " + e.msg);
  }
  if (!root.IsMap()) throw ConfigError(name, 1, 1, "", "expected a YAML map at the top level, got " + describe(root));
  check_keys(root, name, "");
  return StrictDocument(root, name);
}

StrictNode StrictDocument::root() const { return StrictNode(this, root_, ""); }

void StrictDocument::check_read(const YAML::Node& node, const std::string& path) const {
  if (!node.IsMap()) return;
  for (const auto& kv : node) {
    const std::string key = kv.first.Scalar();
    const std::string child = path.empty() ? key : path + "." + key;
    if (read_->count(child) == 0) {
      const YAML::Mark m = kv.first.Mark();
      throw ConfigError(name_, one_based(m.line), one_based(m.column), child,
                        "unknown key (misspelt, or not part of this config's schema)");
    }
    check_read(kv.second, child);
  }
}

void StrictDocument::finish() const { check_read(root_, ""); }

void StrictNode::fail(const std::string& key, const std::string& expected) const {
  YAML::Node at = node_;
  if (!key.empty() && node_.IsMap() && node_[key]) at = node_[key];
  const YAML::Mark m = at.Mark();
  throw ConfigError(doc_->name(), one_based(m.line), one_based(m.column), key.empty() ? path_ : join(key), expected);
}

bool StrictNode::has(const std::string& key) const { return node_.IsMap() && node_[key]; }

YAML::Node StrictNode::value(const std::string& key) const {
  if (!node_.IsMap()) fail("", "expected a map, got " + describe(node_));
  const YAML::Node v = node_[key];
  if (!v) {
    const YAML::Mark m = node_.Mark();  // the missing key belongs to this map
    throw ConfigError(doc_->name(), one_based(m.line), one_based(m.column), join(key),
                      "missing required key (expected in the map at this line)");
  }
  doc_->mark(join(key));
  return v;
}

StrictNode StrictNode::child(const std::string& key) const {
  const YAML::Node v = value(key);
  if (!v.IsMap()) fail(key, "expected a map, got " + describe(v));
  return StrictNode(doc_, v, join(key));
}

std::vector<std::string> StrictNode::keys() const {
  std::vector<std::string> out;
  if (!node_.IsMap()) fail("", "expected a map, got " + describe(node_));
  for (const auto& kv : node_) out.push_back(kv.first.Scalar());
  return out;
}

namespace {

// Parses a YAML scalar as a finite number, or explains why not.
bool parse_number(const YAML::Node& v, double& out, std::string& why) {
  if (!v.IsScalar()) {
    why = "expected a number, got " + describe(v);
    return false;
  }
  const std::string& s = v.Scalar();
  try {
    out = v.as<double>();
  } catch (const YAML::Exception&) {
    why = "expected a number, got '" + s + "'";
    return false;
  }
  if (!std::isfinite(out)) {
    why = "expected a finite number, got '" + s + "'";
    return false;
  }
  return true;
}

bool check_bound(double x, Bound bound, std::string& why) {
  if (bound == Bound::kPositive && !(x > 0)) {
    why = "expected a positive number, got " + format_number(x);
    return false;
  }
  if (bound == Bound::kNonNegative && !(x >= 0)) {
    why = "expected a non-negative number, got " + format_number(x);
    return false;
  }
  return true;
}

}  // namespace

double StrictNode::number(const std::string& key, Bound bound) const {
  const YAML::Node v = value(key);
  double x = 0;
  std::string why;
  if (!parse_number(v, x, why) || !check_bound(x, bound, why)) fail(key, why);
  return x;
}

double StrictNode::number(const std::string& key, Bound bound, double max,
                          const std::string& unit) const {
  const double x = number(key, bound);
  if (x > max) {
    const std::string lower = bound == Bound::kPositive      ? "(0"
                              : bound == Bound::kNonNegative ? "[0"
                                                             : "(-inf";
    fail(key, "expected a number in " + lower + ", " + format_number(max) + "]" +
                  (unit.empty() ? "" : " " + unit) + ", got " + format_number(x));
  }
  return x;
}

double StrictNode::number_in(const std::string& key, double lo, double hi) const {
  const double x = number(key);
  if (x < lo || x > hi) fail(key, "expected a number in [" + format_number(lo) + ", " + format_number(hi) + "], got " + format_number(x));
  return x;
}

int StrictNode::integer(const std::string& key, int lo, int hi) const {
  const YAML::Node v = value(key);
  long long x = 0;
  try {
    if (!v.IsScalar()) throw YAML::Exception(YAML::Mark(), "");
    x = v.as<long long>();
  } catch (const YAML::Exception&) {
    fail(key, "expected an integer, got " + describe(v));
  }
  if (x < lo || x > hi) fail(key, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(x));
  return static_cast<int>(x);
}

bool StrictNode::boolean(const std::string& key) const {
  const YAML::Node v = value(key);
  try {
    if (v.IsScalar()) return v.as<bool>();
  } catch (const YAML::Exception&) {
  }
  fail(key, "expected true or false, got " + describe(v));
}

std::string StrictNode::string(const std::string& key, const std::vector<std::string>& allowed) const {
  const YAML::Node v = value(key);
  if (!v.IsScalar()) fail(key, "expected a string, got " + describe(v));
  const std::string s = v.Scalar();
  if (allowed.empty()) return s;
  for (const auto& a : allowed)
    if (a == s) return s;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  fail(key, "expected one of {" + list + "}, got '" + s + "'");
}

std::vector<double> StrictNode::number_list(const std::string& key, std::size_t expected_length, Bound bound) const {
  const YAML::Node v = value(key);
  if (!v.IsSequence() || v.size() != expected_length)
    fail(key, "expected a list of " + std::to_string(expected_length) + " numbers, got " +
                  (v.IsSequence() ? "a list of " + std::to_string(v.size()) : describe(v)));
  std::vector<double> out(expected_length);
  for (std::size_t i = 0; i < expected_length; ++i) {
    std::string why;
    if (!parse_number(v[i], out[i], why) || !check_bound(out[i], bound, why)) {
      const YAML::Mark m = v[i].Mark();
      throw ConfigError(doc_->name(), one_based(m.line), one_based(m.column), join(key) + "[" + std::to_string(i) + "]", why);
    }
  }
  return out;
}

std::array<double, 2> StrictNode::interval(const std::string& key, Bound bound, bool strict) const {
  const auto v = numbers<2>(key, bound);
  if (strict ? v[0] >= v[1] : v[0] > v[1])
    fail(key, std::string("expected [lower, upper] with ") + (strict ? "lower < upper" : "lower <= upper") + ", got [" +
                  format_number(v[0]) + ", " + format_number(v[1]) + "] (reversed)");
  return v;
}

}  // namespace springbok::model
