#include "robot/mjcf.hpp"

#include <mujoco/mujoco.h>
#include <tinyxml2.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "robot/data_path.hpp"

namespace rekep::robot {

namespace {

using tinyxml2::XMLDocument;
using tinyxml2::XMLElement;
using tinyxml2::XMLNode;

// Attributes that name an element or refer to one by name; `class`/`childclass` (defaults) stay unprefixed.
constexpr std::array<const char*, 12> kNameAttributes = {"name", "joint", "joint1", "joint2", "body1", "body2",
                                                         "body", "site",  "tendon", "geom1",  "geom2", "target"};

void parse(XMLDocument& doc, const std::string& xml, const std::string& source) {
  if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS)
    throw ModelError(source + ": malformed XML: " + doc.ErrorStr());
  const XMLElement* root = doc.RootElement();
  if (root == nullptr || std::strcmp(root->Name(), "mujoco") != 0)
    throw ModelError(source + ": not an MJCF document (root element must be <mujoco>)");
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ModelError(path + ": cannot open the file");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void prefix_names(XMLElement* e, const std::string& prefix) {
  for (const char* a : kNameAttributes)
    if (const char* v = e->Attribute(a)) e->SetAttribute(a, (prefix + v).c_str());
  for (XMLElement* c = e->FirstChildElement(); c != nullptr; c = c->NextSiblingElement()) prefix_names(c, prefix);
}

std::string numbers(std::initializer_list<double> xs) {
  std::ostringstream s;
  s.precision(17);
  bool first = true;
  for (double x : xs) {
    s << (first ? "" : " ") << x;
    first = false;
  }
  return s.str();
}

// Appends the arm's sections (from the arm file's root `arm`) to the scene's root `scene`.
void add_arms(XMLDocument& out, XMLElement* scene, const XMLElement* arm, const std::string& arm_file,
              const std::vector<ArmPlacement>& arms) {
  if (const XMLElement* d = arm->FirstChildElement("default")) scene->InsertEndChild(d->DeepClone(&out));
  for (const ArmPlacement& p : arms) {
    for (const XMLElement* sec = arm->FirstChildElement(); sec != nullptr; sec = sec->NextSiblingElement()) {
      const std::string name = sec->Name();
      if (name == "compiler" || name == "option" || name == "default") continue;
      auto* copy = sec->DeepClone(&out)->ToElement();
      prefix_names(copy, p.prefix);
      if (name == "worldbody") {
        XMLElement* base = copy->FirstChildElement("body");
        if (base == nullptr) throw ModelError(arm_file + ": <worldbody> has no arm <body>");
        const math::Quat& q = p.base.orientation;
        base->SetAttribute("pos", numbers({p.base.position.x(), p.base.position.y(), p.base.position.z()}).c_str());
        base->SetAttribute("quat", numbers({q.w(), q.x(), q.y(), q.z()}).c_str());
      }
      scene->InsertEndChild(copy);
    }
  }
}

// Removes, recursively, every geom and the hand bodies (with their fingers) named in `hands`.
void strip_kinematic(XMLElement* e, const std::vector<std::string>& hands) {
  for (XMLElement* c = e->FirstChildElement(); c != nullptr;) {
    XMLElement* next = c->NextSiblingElement();
    const std::string tag = c->Name();
    const char* name = c->Attribute("name");
    const bool hand = tag == "body" && name != nullptr && std::find(hands.begin(), hands.end(), name) != hands.end();
    if (tag == "geom" || hand)
      e->DeleteChild(c);
    else
      strip_kinematic(c, hands);
    c = next;
  }
}

void set_compiler(XMLDocument& doc, XMLElement* root, const std::string& source) {
  XMLElement* c = root->FirstChildElement("compiler");
  if (c == nullptr) {
    c = doc.NewElement("compiler");
    root->InsertFirstChild(c);
  }
  if (const char* angle = c->Attribute("angle"); angle != nullptr && std::strcmp(angle, "radian") != 0)
    throw ModelError(source + ": <compiler angle=\"" + angle + "\">: scenes with arms must use radians");
  c->SetAttribute("angle", "radian");
  c->SetAttribute("autolimits", "true");
}

}  // namespace

std::string panda_arm_file() { return find_data("models/panda/arm.xml", "the Panda arm model").string(); }

std::vector<ArmPlacement> dual_arm_placements(double separation, double base_height) {
  ArmPlacement left{"left_", {}};
  left.base.position = {-separation / 2, 0.0, base_height};
  ArmPlacement right{"right_", {}};
  right.base.position = {separation / 2, 0.0, base_height};
  right.base.orientation = math::Quat(Eigen::AngleAxisd(M_PI, math::Vec3::UnitZ()));
  return {left, right};
}

std::string compose_mjcf(const std::string& scene_xml, const std::string& scene_source,
                         const std::vector<ArmPlacement>& arms, const std::string& arm_file) {
  XMLDocument scene, arm;
  parse(scene, scene_xml, scene_source);
  parse(arm, read_text(arm_file), arm_file);
  for (std::size_t i = 0; i < arms.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (arms[i].prefix == arms[j].prefix)
        throw ModelError(scene_source + ": arms " + std::to_string(j) + " and " + std::to_string(i) +
                         " share the name prefix \"" + arms[i].prefix + "\"");
  XMLElement* root = scene.RootElement();
  set_compiler(scene, root, scene_source);
  if (!arms.empty()) add_arms(scene, root, arm.RootElement(), arm_file, arms);
  tinyxml2::XMLPrinter printer;
  scene.Print(&printer);
  return printer.CStr();
}

std::string arms_mjcf(const std::vector<ArmPlacement>& arms, const std::string& arm_file, ArmDetail detail) {
  const std::string full = compose_mjcf("<mujoco model=\"arms\"/>", "arms", arms, arm_file);
  if (detail == ArmDetail::full) return full;
  XMLDocument doc;
  parse(doc, full, arm_file);
  XMLElement* root = doc.RootElement();
  for (const char* section : {"tendon", "equality", "actuator", "contact"})
    while (XMLElement* s = root->FirstChildElement(section)) root->DeleteChild(s);
  std::vector<std::string> hands;
  for (const ArmPlacement& a : arms) hands.push_back(ArmNames(a.prefix).hand);
  strip_kinematic(root, hands);
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

void ModelDeleter::operator()(mjModel_* m) const { mj_deleteModel(m); }

ModelPtr load_mjcf(const std::string& xml, const std::string& source) {
  // mjVFS holds its file table inline (megabytes): keep it off the stack.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), source.c_str(), static_cast<int>(xml.size())) != 0)
    throw ModelError(source + ": cannot stage the MJCF text for MuJoCo");
  const int slot = mj_findFileVFS(vfs.get(), source.c_str());
  std::memcpy(vfs->filedata[slot], xml.data(), xml.size());
  std::array<char, 1024> error{};
  mjModel* m = mj_loadXML(source.c_str(), vfs.get(), error.data(), static_cast<int>(error.size()));
  mj_deleteVFS(vfs.get());
  if (m == nullptr) throw ModelError(source + ": MuJoCo cannot load the model: " + error.data());
  return ModelPtr(m);
}

ModelPtr load_mjcf_file(const std::string& path) { return load_mjcf(read_text(path), path); }

ArmNames::ArmNames(const std::string& prefix)
    : gripper(prefix + "gripper"),
      opening(prefix + "opening"), finger_joint{prefix + "finger_joint1", prefix + "finger_joint2"},
      finger_body{prefix + "finger1", prefix + "finger2"}, hand(prefix + "hand"), ee(prefix + "ee"),
      flange(prefix + "flange"), base(prefix + "link0"), velocity_limit(prefix + "velocity_limit"), prefix_(prefix) {}

std::string ArmNames::joint(int i) const { return prefix_ + "joint" + std::to_string(i); }
std::string ArmNames::actuator(int i) const { return prefix_ + "actuator" + std::to_string(i); }

}  // namespace rekep::robot
