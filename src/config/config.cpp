#include "config/config.hpp"

#include <fstream>
#include <sstream>

#include "config/yaml_io.hpp"

namespace rekep::config {

Config load_yaml(const std::string& text, const std::string& source) { return load_yaml(text, source, Config{}); }

Config load_yaml(const std::string& text, const std::string& source, Config base) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source + ": not valid YAML: " + e.what());
  }
  Config c = std::move(base);
  try {
    YamlReader r(root, "");
    c.visit(r);
    r.reject_unknown();
    Validator v(root, "");
    c.visit(v);
  } catch (const ConfigError& e) {
    throw ConfigError(source + ": " + e.what());
  } catch (const YAML::Exception& e) {  // a conversion the checks did not foresee: still the file's fault
    throw ConfigError(source + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  return c;
}

void validate(const Config& c) {
  Config copy = c;
  Validator v(YAML::Node(), "");
  copy.visit(v);
}

Config load_file(const std::string& path) { return load_file(path, Config{}); }

Config load_file(const std::string& path, Config base) {
  std::ifstream in(path);
  if (!in) throw ConfigError("config file '" + path + "' cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  return load_yaml(ss.str(), path, std::move(base));
}

Config load_file_if_given(const std::string& path, Config base) {
  return path.empty() ? base : load_file(path, std::move(base));
}

std::string dump_yaml(const Config& c) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  YamlWriter w(out);
  Config copy = c;
  copy.visit(w);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace rekep::config
