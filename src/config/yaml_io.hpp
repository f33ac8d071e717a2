// Generic YAML reading, writing and checking of config structs that have `visit` (config/fields.hpp).
// Unknown keys are an error naming the key and where it is; so is a value of the wrong type, and (Validator) a
// value outside its field's Range or breaking its struct's `check`.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <charconv>
#include <set>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "config/fields.hpp"

namespace rekep::config {

// Shortest text that reads back to the same double.
inline std::string format_double(double x) {
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, x);
  std::string s(buf, res.ptr);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // keep it a float in YAML
  return s;
}

template <class T>
concept Numeric = std::is_same_v<T, int> || std::is_same_v<T, double> || std::is_same_v<T, std::vector<double>> ||
    std::is_same_v<T, std::vector<int>> || std::is_same_v<T, Eigen::Vector3d>;

template <class T>
concept HasVisit = std::is_class_v<T> && !std::is_same_v<T, std::string> && !std::is_same_v<T, std::vector<double>> &&
                   !std::is_same_v<T, std::vector<int>> && !std::is_same_v<T, Eigen::Vector3d>;

class YamlWriter {
 public:
  explicit YamlWriter(YAML::Emitter& out) : out_(out) {}

  template <class T>
  void operator()(const char* key, T& value, const char* doc) {
    out_ << YAML::Key << key << YAML::Value;
    if constexpr (HasVisit<T>) {
      out_ << YAML::BeginMap;
      value.visit(*this);
      out_ << YAML::EndMap;
    } else {
      write(value);
    }
    if (doc && *doc && !HasVisit<T>) out_ << YAML::Comment(doc);
  }
  template <class T>
  void operator()(const char* key, T& value, const char* doc, Range range) {
    out_ << YAML::Key << key << YAML::Value;
    write(value);
    out_ << YAML::Comment(std::string(doc) + "; allowed " + range.text());
  }
  template <class E>
  void operator()(const char* key, E& value, const char* doc, Choices<E> choices) {
    out_ << YAML::Key << key << YAML::Value;
    std::string names;
    for (const auto& [e, name] : choices) {
      if (e == value) out_ << name;
      names += names.empty() ? "" : "|";
      names += name;
    }
    out_ << YAML::Comment(std::string(doc) + " (" + names + ")");
  }

 private:
  void write(bool v) { out_ << (v ? "true" : "false"); }
  void write(int v) { out_ << v; }
  void write(double v) { out_ << format_double(v); }
  void write(const std::string& v) { out_ << YAML::DoubleQuoted << v; }
  void write(const std::vector<int>& v) {
    out_ << YAML::Flow << YAML::BeginSeq;
    for (int x : v) out_ << x;
    out_ << YAML::EndSeq;
  }
  template <class Vec>
  void write_doubles(const Vec& v, Eigen::Index n) {
    out_ << YAML::Flow << YAML::BeginSeq;
    for (Eigen::Index i = 0; i < n; ++i) out_ << format_double(v[i]);
    out_ << YAML::EndSeq;
  }
  void write(const std::vector<double>& v) { write_doubles(v, static_cast<Eigen::Index>(v.size())); }
  void write(const Eigen::Vector3d& v) { write_doubles(v, 3); }

  YAML::Emitter& out_;
};

class YamlReader {
 public:
  YamlReader(const YAML::Node& node, std::string path) : node_(node), path_(std::move(path)) {
    if (node_ && !node_.IsNull() && !node_.IsMap()) throw ConfigError(where() + ": expected a mapping");
  }

  template <class T>
  void operator()(const char* key, T& value, const char*) {
    known_.insert(key);
    const YAML::Node child = node_ ? node_[key] : YAML::Node();
    if (!child || child.IsNull()) return;  // absent: keep the default
    const std::string p = path_.empty() ? key : path_ + "." + key;
    if constexpr (HasVisit<T>) {
      YamlReader sub(child, p);
      value.visit(sub);
      sub.reject_unknown();
    } else {
      read(child, p, value);
    }
  }
  template <class T>
  void operator()(const char* key, T& value, const char* doc, Range) {  // the range: Validator's
    (*this)(key, value, doc);
  }
  template <class E>
  void operator()(const char* key, E& value, const char*, Choices<E> choices) {
    known_.insert(key);
    const YAML::Node child = node_ ? node_[key] : YAML::Node();
    if (!child || child.IsNull()) return;
    const std::string p = path_.empty() ? key : path_ + "." + key;
    std::string s;
    read(child, p, s);
    std::string names;
    for (const auto& [e, name] : choices) {
      if (s == name) {
        value = e;
        return;
      }
      names += names.empty() ? "" : ", ";
      names += name;
    }
    throw ConfigError(p + ": '" + s + "' is not one of: " + names);
  }

  void reject_unknown() const {
    if (!node_ || !node_.IsMap()) return;
    for (const auto& kv : node_) {
      if (!kv.first.IsScalar())
        throw ConfigError(where() + " (line " + std::to_string(kv.first.Mark().line + 1) +
                          "): a key must be a name, not empty, a list or a mapping");
      const std::string k = kv.first.as<std::string>();
      if (!known_.count(k)) {
        std::string known;
        for (const auto& s : known_) known += (known.empty() ? "" : ", ") + s;
        throw ConfigError("unknown config key '" + (path_.empty() ? k : path_ + "." + k) + "' (line " +
                          std::to_string(kv.first.Mark().line + 1) + "); known keys here: " + known);
      }
    }
  }

 private:
  std::string where() const { return path_.empty() ? "config" : path_; }
  template <class T>
  static void scalar(const YAML::Node& n, const std::string& p, T& out, const char* what) {
    if (!n.IsScalar()) throw ConfigError(p + ": expected " + what);
    try {
      out = n.as<T>();
    } catch (const YAML::Exception&) {
      throw ConfigError(p + ": '" + n.Scalar() + "' is not " + what + " (line " + std::to_string(n.Mark().line + 1) +
                        ")");
    }
  }
  static void read(const YAML::Node& n, const std::string& p, bool& v) { scalar(n, p, v, "a boolean"); }
  static void read(const YAML::Node& n, const std::string& p, int& v) { scalar(n, p, v, "an integer"); }
  static void read(const YAML::Node& n, const std::string& p, double& v) { scalar(n, p, v, "a number"); }
  static void read(const YAML::Node& n, const std::string& p, std::string& v) { scalar(n, p, v, "a string"); }
  template <class T>
  static void seq(const YAML::Node& n, const std::string& p, std::vector<T>& v, const char* what) {
    if (!n.IsSequence()) throw ConfigError(p + ": expected a list of " + what);
    v.clear();
    for (std::size_t i = 0; i < n.size(); ++i) {
      T x{};
      scalar(n[i], p + "[" + std::to_string(i) + "]", x, what);
      v.push_back(x);
    }
  }
  static void read(const YAML::Node& n, const std::string& p, std::vector<double>& v) { seq(n, p, v, "numbers"); }
  static void read(const YAML::Node& n, const std::string& p, std::vector<int>& v) { seq(n, p, v, "integers"); }
  static void read(const YAML::Node& n, const std::string& p, Eigen::Vector3d& v) {
    std::vector<double> x;
    seq(n, p, x, "numbers");
    if (x.size() != 3) throw ConfigError(p + ": expected 3 numbers, got " + std::to_string(x.size()));
    v = Eigen::Vector3d(x[0], x[1], x[2]);
  }

  YAML::Node node_;
  std::string path_;
  std::set<std::string> known_;
};

// A value as the errors quote it: "-5", "0.25", "[0.1, 0.6, 1.2]".
inline std::string value_text(int x) { return std::to_string(x); }
inline std::string value_text(double x) { return format_double(x); }
template <class Vec>
std::string value_text(const Vec& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(v.size()); ++i) s += (i ? ", " : "") + value_text(v[i]);
  return s + "]";
}

// Checks a loaded config: every numeric field against its Range (vectors element by element), then each struct's
// `check`. Throws ConfigError naming the dotted key, the value, the allowed range, and the YAML line when `node`
// (the text that was read, or a null node) set the key.
class Validator {
 public:
  Validator(const YAML::Node& node, std::string path) : node_(node), path_(std::move(path)) {}

  template <class T>
  void operator()(const char* key, T& value, const char*) {
    static_assert(!Numeric<T>, "a numeric config field needs a Range: v(key, field, doc, config::at_least(0))");
    if constexpr (HasVisit<T>) {
      Validator sub(child(key), dotted(key));
      value.visit(sub);
      if constexpr (requires { value.check(sub); }) value.check(sub);
    }
  }
  template <class T>
  void operator()(const char* key, T& value, const char*, Range range) {
    if constexpr (std::is_arithmetic_v<T>) {
      if (!range.contains(static_cast<double>(value)))
        fail(key, dotted(key) + " = " + value_text(value) + " is outside its allowed range " + range.text());
    } else {
      for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(value.size()); ++i)
        if (!range.contains(static_cast<double>(value[i])))
          fail(key, dotted(key) + "[" + std::to_string(i) + "] = " + value_text(value[i]) +
                        " is outside its allowed range " + range.text());
    }
  }
  template <class E>
  void operator()(const char*, E&, const char*, Choices<E>) {}  // the reader accepts only the names

  // A rule between fields, stated by the struct's `check`: `key`'s value must be as `what` says when !ok.
  template <class T>
  void require(bool ok, const char* key, const T& value, const std::string& what) {
    if (!ok) fail(key, dotted(key) + " = " + value_text(value) + " " + what);
  }
  // `lo` below `hi` (every coordinate of a vector); `or_equal`: at most `hi`.
  template <class T>
  void ordered(const char* lo_key, const T& lo, const char* hi_key, const T& hi, bool or_equal = false) {
    bool ok = true;
    if constexpr (std::is_arithmetic_v<T>) {
      ok = or_equal ? lo <= hi : lo < hi;
    } else {
      for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(lo.size()); ++i)
        ok &= or_equal ? lo[i] <= hi[i] : lo[i] < hi[i];
    }
    require(ok, lo_key, lo,
            std::string("must be ") + (or_equal ? "at most " : "below ") + dotted(hi_key) + " = " + value_text(hi) +
                (std::is_arithmetic_v<T> ? "" : " in every coordinate"));
  }

 private:
  YAML::Node child(const char* key) const { return node_ && node_.IsMap() ? node_[key] : YAML::Node(); }
  std::string dotted(const char* key) const { return path_.empty() ? key : path_ + "." + key; }
  [[noreturn]] void fail(const char* key, std::string msg) const {
    const YAML::Node n = child(key);
    if (n) msg += " (line " + std::to_string(n.Mark().line + 1) + ")";
    throw ConfigError(msg);
  }

  const YAML::Node node_;
  std::string path_;
};

}  // namespace rekep::config
