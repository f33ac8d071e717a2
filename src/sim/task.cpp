#include "sim/task.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <set>

namespace rekep::sim {

namespace {

namespace fs = std::filesystem;
constexpr double kDeg = M_PI / 180.0;

// Reads one task file; every error names the file, the key path and the line.
class Reader {
 public:
  explicit Reader(fs::path file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const YAML::Node& n, const std::string& where, const std::string& what) const {
    const int line = n.IsDefined() && n.Mark().line >= 0 ? n.Mark().line + 1 : 0;
    throw TaskError(file_.string() + (line ? ":" + std::to_string(line) : "") + ": " + where + ": " + what);
  }
  YAML::Node need(const YAML::Node& n, const std::string& key, const std::string& where) const {
    if (!n.IsMap()) fail(n, where, "expected a mapping");
    YAML::Node v = n[key];
    if (!v) fail(n, where, "missing key '" + key + "'");
    return v;
  }
  void only(const YAML::Node& n, const std::set<std::string>& keys, const std::string& where) const {
    if (!n.IsMap()) fail(n, where, "expected a mapping");
    for (const auto& kv : n) {
      if (!kv.first.IsScalar()) fail(kv.first, where, "a key must be a name, not a list or a mapping");
      const std::string k = kv.first.as<std::string>();
      if (!keys.count(k)) fail(kv.first, where, "unknown key '" + k + "'");
    }
  }
  std::string str(const YAML::Node& n, const std::string& where) const {
    if (!n.IsScalar()) fail(n, where, "expected a string");
    return n.as<std::string>();
  }
  double num(const YAML::Node& n, const std::string& where) const {
    double x = 0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, x) || !std::isfinite(x))
      fail(n, where, "expected a finite number, got '" + (n.IsScalar() ? n.Scalar() : std::string("?")) + "'");
    return x;
  }
  int integer(const YAML::Node& n, const std::string& where) const {
    int x = 0;
    if (!n.IsScalar() || !YAML::convert<int>::decode(n, x)) fail(n, where, "expected an integer");
    return x;
  }
  bool boolean(const YAML::Node& n, const std::string& where) const {
    bool x = false;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, x)) fail(n, where, "expected true or false");
    return x;
  }
  template <int N>
  Eigen::Matrix<double, N, 1> vec(const YAML::Node& n, const std::string& where) const {
    if (!n.IsSequence() || n.size() != N) fail(n, where, "expected a list of " + std::to_string(N) + " numbers");
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v[i] = num(n[i], where + "[" + std::to_string(i) + "]");
    return v;
  }
  Eigen::Vector2d range(const YAML::Node& n, const std::string& where, double scale) const {
    Eigen::Vector2d r = vec<2>(n, where) * scale;
    if (r[0] > r[1]) fail(n, where, "lower end above upper end");
    return r;
  }
  int object(const Task& t, const YAML::Node& n, const std::string& where) const {
    const std::string name = str(n, where);
    const int i = t.object_index(name);
    if (i < 0) fail(n, where, "unknown object '" + name + "' (not in 'objects')");
    return i;
  }
  // A cloth node's body name: one of `cloths`' prefixes, then <row>_<col> (the scene is checked by the env).
  std::string cloth_node(const Task& t, const YAML::Node& n, const std::string& where) const {
    const std::string name = str(n, where);
    const int c = t.cloth_index(name);
    if (c < 0) fail(n, where, "'" + name + "' is not a node of a cloth in 'cloths' (<prefix><row>_<col>)");
    return name;
  }
  // What the entry n (keypoint, disturbance) names: `object` (an index into t.objects) or `body` (a cloth's node).
  void object_or_node(const Task& t, const YAML::Node& n, const std::string& where, int& object,
                      std::string& body) const {
    if (n["body"] && !n["object"]) {
      body = cloth_node(t, n["body"], where + ".body");
      return;
    }
    if (n["body"]) fail(n, where, "give 'object' or 'body' (a cloth's node), not both");
    object = this->object(t, need(n, "object", where), where + ".object");
  }

 private:
  fs::path file_;
};

const std::map<std::string, ConditionKind> kKinds = {{"upright_in_container", ConditionKind::upright_in_container},
                                                     {"inside_region", ConditionKind::inside_region},
                                                     {"not_disturbed", ConditionKind::not_disturbed},
                                                     {"particles_in", ConditionKind::particles_in},
                                                     {"aligned", ConditionKind::aligned},
                                                     {"upright", ConditionKind::upright},
                                                     {"no_self_collision", ConditionKind::no_self_collision},
                                                     {"cloth_coverage", ConditionKind::cloth_coverage},
                                                     {"held_near", ConditionKind::held_near}};

// The keys each kind reads, besides kind and name.
std::set<std::string> condition_keys(ConditionKind k) {
  switch (k) {
    case ConditionKind::upright_in_container:
      return {"object",         "axis",          "ends",       "max_tilt_deg", "container",
              "opening_radius", "bottom_height", "rim_height", "released"};
    case ConditionKind::inside_region: return {"object", "points", "frame", "min", "max", "released"};
    case ConditionKind::not_disturbed: return {"bodies", "max_displacement", "max_rotation_deg", "max_contact_force"};
    case ConditionKind::particles_in: return {"particles", "frame", "min", "max", "min_fraction"};
    case ConditionKind::aligned:
      return {"object", "points", "frame", "line_point", "line_direction", "max_distance", "max_angle_deg", "released"};
    case ConditionKind::upright: return {"object", "axis", "max_tilt_deg", "frame", "near_radius"};
    case ConditionKind::no_self_collision: return {};
    case ConditionKind::cloth_coverage: return {"cloth", "max_fraction"};
    case ConditionKind::held_near: return {"arm", "body", "near", "max_distance"};
  }
  return {};
}

// One entry of `success` (src/sim/task.hpp SuccessCondition); `where` is its key path.
SuccessCondition read_condition(const Reader& r, const Task& t, const YAML::Node& n, const std::string& where) {
  if (!n.IsMap()) r.fail(n, where, "expected a mapping");
  SuccessCondition c;
  // `kind` may be left out only in the pen task's original single-condition form.
  if (n["kind"]) {
    const std::string k = r.str(n["kind"], where + ".kind");
    const auto it = kKinds.find(k);
    if (it == kKinds.end()) {
      std::string known;
      for (const auto& [name, kind] : kKinds) known += (known.empty() ? "" : ", ") + name;
      r.fail(n["kind"], where + ".kind", "unknown kind '" + k + "' (known: " + known + ")");
    }
    c.kind = it->second;
  }
  std::set<std::string> keys = condition_keys(c.kind);
  keys.insert({"kind", "name"});
  r.only(n, keys, where);
  c.name = n["name"] ? r.str(n["name"], where + ".name") : kind_name(c.kind);
  const auto key = [&](const char* k) { return where + "." + k; };
  const auto number = [&](const char* k) { return r.num(r.need(n, k, where), key(k)); };
  const auto positive = [&](const char* k) {
    const double x = number(k);
    if (!(x > 0)) r.fail(n[k], key(k), "must be > 0");
    return x;
  };
  const auto unit = [&](const char* k) {
    const Eigen::Vector3d v = r.vec<3>(r.need(n, k, where), key(k));
    if (v.norm() < 1e-9) r.fail(n[k], key(k), "zero vector");
    return Eigen::Vector3d(v.normalized());
  };
  const auto points = [&](std::size_t min_count) {
    std::vector<Eigen::Vector3d> pts;
    const YAML::Node ps = n["points"];
    if (!ps) return pts;
    if (!ps.IsSequence() || ps.size() < min_count)
      r.fail(ps, key("points"), "expected a list of at least " + std::to_string(min_count) + " points");
    for (std::size_t i = 0; i < ps.size(); ++i)
      pts.push_back(r.vec<3>(ps[i], key("points") + "[" + std::to_string(i) + "]"));
    return pts;
  };
  const auto box = [&] {
    c.box_min = r.vec<3>(r.need(n, "min", where), key("min"));
    c.box_max = r.vec<3>(r.need(n, "max", where), key("max"));
    for (int i = 0; i < 3; ++i)
      if (c.box_min[i] >= c.box_max[i]) r.fail(n["max"], where, "min[" + std::to_string(i) + "] >= max");
  };
  if (keys.count("object")) c.object = r.object(t, r.need(n, "object", where), key("object"));
  if (n["released"]) c.released = r.boolean(n["released"], key("released"));
  switch (c.kind) {
    case ConditionKind::upright_in_container: {
      c.frame = r.object(t, r.need(n, "container", where), key("container"));
      c.axis = unit("axis");
      const YAML::Node ends = r.need(n, "ends", where);
      if (!ends.IsSequence() || ends.size() != 2) r.fail(ends, key("ends"), "expected two points");
      c.end_a = r.vec<3>(ends[0], key("ends") + "[0]");
      c.end_b = r.vec<3>(ends[1], key("ends") + "[1]");
      c.max_tilt = number("max_tilt_deg") * kDeg;
      c.opening_radius = positive("opening_radius");
      if (n["bottom_height"]) c.bottom_height = r.num(n["bottom_height"], key("bottom_height"));
      c.rim_height = number("rim_height");
      c.released = n["released"] ? c.released : true;
      break;
    }
    case ConditionKind::inside_region:
      c.frame = r.object(t, r.need(n, "frame", where), key("frame"));
      c.points = points(1);
      if (c.points.empty()) c.points.push_back(Eigen::Vector3d::Zero());
      box();
      break;
    case ConditionKind::not_disturbed: {
      const YAML::Node bs = r.need(n, "bodies", where);
      if (!bs.IsSequence() || bs.size() == 0) r.fail(bs, key("bodies"), "expected a non-empty list of body names");
      for (std::size_t i = 0; i < bs.size(); ++i)
        c.bodies.push_back(r.str(bs[i], key("bodies") + "[" + std::to_string(i) + "]"));
      if (n["max_displacement"]) c.max_displacement = positive("max_displacement");
      if (n["max_rotation_deg"]) c.max_rotation = positive("max_rotation_deg") * kDeg;
      if (n["max_contact_force"]) c.max_contact_force = positive("max_contact_force");
      if (!n["max_displacement"] && !n["max_rotation_deg"] && !n["max_contact_force"])
        r.fail(n, where, "give at least one of max_displacement, max_rotation_deg, max_contact_force");
      break;
    }
    case ConditionKind::particles_in:
      c.particles = r.str(r.need(n, "particles", where), key("particles"));
      if (c.particles.empty()) r.fail(n["particles"], key("particles"), "empty name prefix");
      c.frame = r.object(t, r.need(n, "frame", where), key("frame"));
      box();
      c.min_fraction = number("min_fraction");
      if (!(c.min_fraction > 0 && c.min_fraction <= 1))
        r.fail(n["min_fraction"], key("min_fraction"), "must lie in (0, 1]");
      break;
    case ConditionKind::aligned:
      c.frame = r.object(t, r.need(n, "frame", where), key("frame"));
      c.points = points(2);
      if (c.points.empty()) r.fail(n, where, "missing key 'points'");
      if ((c.points.back() - c.points.front()).norm() < 1e-6)
        r.fail(n["points"], key("points"), "first and last point coincide");
      c.line_point = r.vec<3>(r.need(n, "line_point", where), key("line_point"));
      c.line_direction = unit("line_direction");
      c.max_distance = positive("max_distance");
      c.max_angle = positive("max_angle_deg") * kDeg;
      break;
    case ConditionKind::upright:
      c.axis = unit("axis");
      c.max_tilt = positive("max_tilt_deg") * kDeg;
      if (n["frame"]) {
        c.frame = r.object(t, n["frame"], key("frame"));
        c.near_radius = positive("near_radius");
      } else if (n["near_radius"]) {
        r.fail(n["near_radius"], key("near_radius"), "needs 'frame' (the object it is measured from)");
      }
      break;
    case ConditionKind::no_self_collision:
      if (t.arms.size() != 2) r.fail(n, where, "needs two arms (the task has " + std::to_string(t.arms.size()) + ")");
      break;
    case ConditionKind::cloth_coverage: {
      const std::string prefix = r.str(r.need(n, "cloth", where), key("cloth"));
      for (std::size_t i = 0; i < t.cloths.size(); ++i)
        if (t.cloths[i].prefix == prefix) c.cloth = int(i);
      if (c.cloth < 0) r.fail(n["cloth"], key("cloth"), "unknown cloth '" + prefix + "' (not a prefix in 'cloths')");
      c.max_fraction = number("max_fraction");
      if (!(c.max_fraction > 0 && c.max_fraction <= 1))
        r.fail(n["max_fraction"], key("max_fraction"), "must lie in (0, 1]");
      break;
    }
    case ConditionKind::held_near: {
      const std::string prefix = r.str(r.need(n, "arm", where), key("arm"));
      for (std::size_t i = 0; i < t.arms.size(); ++i)
        if (t.arms[i].prefix == prefix) c.arm = int(i);
      if (c.arm < 0) r.fail(n["arm"], key("arm"), "unknown arm '" + prefix + "' (not a prefix in 'arms')");
      c.body = r.cloth_node(t, r.need(n, "body", where), key("body"));
      c.near = r.cloth_node(t, r.need(n, "near", where), key("near"));
      if (c.body == c.near) r.fail(n["near"], key("near"), "the same node as 'body'");
      c.max_distance = positive("max_distance");
      break;
    }
  }
  return c;
}

}  // namespace

const char* kind_name(ConditionKind k) {
  for (const auto& [name, kind] : kKinds)
    if (kind == k) return name.c_str();
  return "?";
}

Eigen::Vector3d hand_position(const PersonHand& hand, const Eigen::Vector3d& start, const Eigen::Vector3d& shift,
                              double t) {
  Eigen::Vector3d from = start;
  double t_from = 0.0;
  for (const HandWaypoint& w : hand.waypoints) {
    const Eigen::Vector3d to = start + shift + w.offset;
    if (t < w.time) return from + (to - from) * ((t - t_from) / (w.time - t_from));
    from = to;
    t_from = w.time;
  }
  return from;
}

int Task::object_index(const std::string& n) const {
  for (std::size_t i = 0; i < objects.size(); ++i)
    if (objects[i].name == n) return int(i);
  return -1;
}

int Task::cloth_index(const std::string& body) const {
  for (std::size_t i = 0; i < cloths.size(); ++i)
    if (body.size() > cloths[i].prefix.size() && body.rfind(cloths[i].prefix, 0) == 0) return int(i);
  return -1;
}

Task load_task(const fs::path& dir) {
  const fs::path file = dir / "task.yaml";
  std::error_code ec;
  if (!fs::exists(file, ec)) throw TaskError(file.string() + ": no such task file (expected <task dir>/task.yaml)");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw TaskError(file.string() + ": cannot read the file");
  return parse_task(std::string(std::istreambuf_iterator<char>(in), {}), dir);
}

namespace {

// The task from task.yaml's parsed root (parse_task).
Task read_task(const YAML::Node& root, const fs::path& dir, const fs::path& file) {
  const Reader r(file);
  r.only(root,
         {"name", "instruction", "scene", "program", "workspace", "arms", "cameras", "vlm_camera", "record_camera",
          "objects", "cloths", "person", "min_object_separation", "keypoints", "success", "disturbances",
          "disturbance_choice", "config"},
         "task");
  Task t;
  t.dir = fs::absolute(dir);
  t.name = r.str(r.need(root, "name", "task"), "name");
  t.instruction = r.str(r.need(root, "instruction", "task"), "instruction");
  t.scene = t.dir / r.str(r.need(root, "scene", "task"), "scene");
  std::error_code ec;  // a name the file system refuses (too long, …) is not found either, never an exception
  if (!fs::exists(t.scene, ec))
    r.fail(root["scene"], "scene", "file not found: " + t.scene.string() + (ec ? " (" + ec.message() + ")" : ""));
  if (root["program"]) t.program = t.dir / r.str(root["program"], "program");
  if (root["config"]) {
    if (!root["config"].IsMap()) r.fail(root["config"], "config", "expected a mapping of config sections");
    YAML::Emitter e;
    e << root["config"];
    t.config_yaml = e.c_str();
  }

  const YAML::Node ws = r.need(root, "workspace", "task");
  r.only(ws, {"min", "max"}, "workspace");
  t.workspace_min = r.vec<3>(r.need(ws, "min", "workspace"), "workspace.min");
  t.workspace_max = r.vec<3>(r.need(ws, "max", "workspace"), "workspace.max");
  for (int i = 0; i < 3; ++i)
    if (t.workspace_min[i] >= t.workspace_max[i]) r.fail(ws, "workspace", "min[" + std::to_string(i) + "] >= max");

  const YAML::Node arms = r.need(root, "arms", "task");
  if (!arms.IsSequence() || arms.size() == 0) r.fail(arms, "arms", "expected a non-empty list");
  for (std::size_t i = 0; i < arms.size(); ++i) {
    const std::string w = "arms[" + std::to_string(i) + "]";
    r.only(arms[i], {"prefix", "base", "yaw_deg"}, w);
    TaskArm a;
    if (arms[i]["prefix"]) a.prefix = r.str(arms[i]["prefix"], w + ".prefix");
    a.base_position = r.vec<3>(r.need(arms[i], "base", w), w + ".base");
    if (arms[i]["yaw_deg"]) a.base_yaw = r.num(arms[i]["yaw_deg"], w + ".yaw_deg") * kDeg;
    t.arms.push_back(a);
  }

  const YAML::Node cams = r.need(root, "cameras", "task");
  if (!cams.IsSequence() || cams.size() == 0) r.fail(cams, "cameras", "expected a non-empty list");
  for (std::size_t i = 0; i < cams.size(); ++i) {
    const std::string w = "cameras[" + std::to_string(i) + "]";
    r.only(cams[i], {"name", "width", "height"}, w);
    TaskCamera c;
    c.name = r.str(r.need(cams[i], "name", w), w + ".name");
    if (cams[i]["width"]) c.width = r.integer(cams[i]["width"], w + ".width");
    if (cams[i]["height"]) c.height = r.integer(cams[i]["height"], w + ".height");
    if (c.width < 16 || c.height < 16 || c.width > 4096 || c.height > 4096)
      r.fail(cams[i], w, "resolution must be within 16..4096 pixels");
    t.cameras.push_back(c);
  }
  auto camera_ref = [&](const char* key) {
    const std::string n = r.str(r.need(root, key, "task"), key);
    for (const TaskCamera& c : t.cameras)
      if (c.name == n) return n;
    r.fail(root[key], key, "camera '" + n + "' is not listed in 'cameras'");
  };
  t.vlm_camera = camera_ref("vlm_camera");
  t.record_camera = camera_ref("record_camera");

  if (const YAML::Node cs = root["cloths"]) {
    if (!cs.IsSequence() || cs.size() == 0) r.fail(cs, "cloths", "expected a non-empty list");
    for (std::size_t i = 0; i < cs.size(); ++i) {
      const std::string w = "cloths[" + std::to_string(i) + "]";
      r.only(cs[i], {"prefix", "deformations"}, w);
      TaskCloth c;
      c.prefix = r.str(r.need(cs[i], "prefix", w), w + ".prefix");
      if (c.prefix.empty()) r.fail(cs[i]["prefix"], w + ".prefix", "empty name prefix");
      for (const TaskCloth& o : t.cloths)
        if (o.prefix.rfind(c.prefix, 0) == 0 || c.prefix.rfind(o.prefix, 0) == 0)
          r.fail(cs[i]["prefix"], w + ".prefix", "'" + c.prefix + "' and '" + o.prefix + "': one starts the other");
      if (const YAML::Node ds = cs[i]["deformations"]) {
        if (!ds.IsSequence()) r.fail(ds, w + ".deformations", "expected a list");
        for (std::size_t j = 0; j < ds.size(); ++j) {
          const std::string wd = w + ".deformations[" + std::to_string(j) + "]";
          r.only(ds[j], {"rows", "cols", "pivot", "yaw_deg"}, wd);
          ClothDeformation d;
          const auto cells = [&](const char* k) {
            const YAML::Node v = r.need(ds[j], k, wd);
            if (!v.IsSequence() || v.size() != 2) r.fail(v, wd + "." + k, "expected [first, last]");
            const Eigen::Vector2i x(r.integer(v[0], wd + "." + k + "[0]"), r.integer(v[1], wd + "." + k + "[1]"));
            if (x[0] < 0 || x[0] > x[1]) r.fail(v, wd + "." + k, "expected 0 <= first <= last");
            return x;
          };
          d.rows = cells("rows");
          d.cols = cells("cols");
          d.pivot = r.vec<2>(r.need(ds[j], "pivot", wd), wd + ".pivot");
          d.yaw = r.range(r.need(ds[j], "yaw_deg", wd), wd + ".yaw_deg", kDeg);
          c.deformations.push_back(d);
        }
      }
      t.cloths.push_back(c);
    }
  }

  if (const YAML::Node p = root["person"]) {
    r.only(p, {"shift", "hands"}, "person");
    if (const YAML::Node sh = p["shift"]) {
      r.only(sh, {"x", "y", "z"}, "person.shift");
      if (sh["x"]) t.person.shift_x = r.range(sh["x"], "person.shift.x", 1.0);
      if (sh["y"]) t.person.shift_y = r.range(sh["y"], "person.shift.y", 1.0);
      if (sh["z"]) t.person.shift_z = r.range(sh["z"], "person.shift.z", 1.0);
    }
    const YAML::Node hs = r.need(p, "hands", "person");
    if (!hs.IsSequence() || hs.size() == 0) r.fail(hs, "person.hands", "expected a non-empty list");
    for (std::size_t i = 0; i < hs.size(); ++i) {
      const std::string w = "person.hands[" + std::to_string(i) + "]";
      r.only(hs[i], {"body", "waypoints"}, w);
      PersonHand h;
      h.body = r.cloth_node(t, r.need(hs[i], "body", w), w + ".body");
      for (const PersonHand& o : t.person.hands)
        if (o.body == h.body) r.fail(hs[i]["body"], w + ".body", "node '" + h.body + "' is held by another hand");
      const YAML::Node wps = r.need(hs[i], "waypoints", w);
      if (!wps.IsSequence() || wps.size() == 0) r.fail(wps, w + ".waypoints", "expected a non-empty list");
      for (std::size_t j = 0; j < wps.size(); ++j) {
        const std::string ww = w + ".waypoints[" + std::to_string(j) + "]";
        r.only(wps[j], {"time_s", "offset"}, ww);
        HandWaypoint hw;
        hw.time = r.num(r.need(wps[j], "time_s", ww), ww + ".time_s");
        if (h.waypoints.empty() ? hw.time < 0 : hw.time <= h.waypoints.back().time)
          r.fail(wps[j]["time_s"], ww + ".time_s", "must be >= 0 and later than the waypoint before");
        hw.offset = r.vec<3>(r.need(wps[j], "offset", ww), ww + ".offset");
        h.waypoints.push_back(hw);
      }
      t.person.hands.push_back(h);
    }
  }

  const YAML::Node objs = t.cloths.empty() ? r.need(root, "objects", "task") : root["objects"];
  if (objs && (!objs.IsSequence() || objs.size() == 0)) r.fail(objs, "objects", "expected a non-empty list");
  for (std::size_t i = 0; objs && i < objs.size(); ++i) {
    const std::string w = "objects[" + std::to_string(i) + "]";
    r.only(objs[i], {"name", "pose_range", "carries"}, w);
    TaskObject o;
    o.name = r.str(r.need(objs[i], "name", w), w + ".name");
    if (t.object_index(o.name) >= 0) r.fail(objs[i], w, "duplicate object '" + o.name + "'");
    if (const YAML::Node pr = objs[i]["pose_range"]) {
      r.only(pr, {"x", "y", "yaw_deg"}, w + ".pose_range");
      PoseRange p;
      p.x = r.range(r.need(pr, "x", w + ".pose_range"), w + ".pose_range.x", 1.0);
      p.y = r.range(r.need(pr, "y", w + ".pose_range"), w + ".pose_range.y", 1.0);
      if (pr["yaw_deg"]) p.yaw = r.range(pr["yaw_deg"], w + ".pose_range.yaw_deg", kDeg);
      o.pose_range = p;
    }
    if (objs[i]["carries"]) o.carries = r.str(objs[i]["carries"], w + ".carries");
    t.objects.push_back(o);
  }
  if (root["min_object_separation"])
    t.min_object_separation = r.num(root["min_object_separation"], "min_object_separation");

  if (const YAML::Node kps = root["keypoints"]) {
    if (!kps.IsSequence()) r.fail(kps, "keypoints", "expected a list");
    for (std::size_t i = 0; i < kps.size(); ++i) {
      const std::string w = "keypoints[" + std::to_string(i) + "]";
      r.only(kps[i], {"object", "body", "position"}, w);
      TaskKeypoint k;
      r.object_or_node(t, kps[i], w, k.object, k.body);
      k.local = r.vec<3>(r.need(kps[i], "position", w), w + ".position");
      t.keypoints.push_back(k);
    }
  }

  if (const YAML::Node s = root["success"]) {
    if (s.IsMap()) {
      t.success.push_back(read_condition(r, t, s, "success"));
    } else if (s.IsSequence() && s.size() > 0) {
      for (std::size_t i = 0; i < s.size(); ++i)
        t.success.push_back(read_condition(r, t, s[i], "success[" + std::to_string(i) + "]"));
    } else {
      r.fail(s, "success", "expected a condition (mapping) or a non-empty list of conditions");
    }
    for (std::size_t i = 0; i < t.success.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if (t.success[i].name == t.success[j].name)
          r.fail(s, "success", "two conditions named '" + t.success[i].name + "' (give each a distinct 'name')");
  }

  if (const YAML::Node ds = root["disturbances"]) {
    if (!ds.IsSequence()) r.fail(ds, "disturbances", "expected a list");
    for (std::size_t i = 0; i < ds.size(); ++i) {
      const std::string w = "disturbances[" + std::to_string(i) + "]";
      r.only(ds[i], {"stage", "object", "body", "start_s", "duration_s", "release", "require_grasped", "waypoints"}, w);
      Disturbance d;
      d.stage = r.integer(r.need(ds[i], "stage", w), w + ".stage");
      if (d.stage < 1) r.fail(ds[i]["stage"], w + ".stage", "stages count from 1");
      r.object_or_node(t, ds[i], w, d.object, d.body);
      d.start = r.num(r.need(ds[i], "start_s", w), w + ".start_s");
      d.duration = r.num(r.need(ds[i], "duration_s", w), w + ".duration_s");
      if (d.start < 0 || d.duration <= 0) r.fail(ds[i], w, "start_s must be >= 0 and duration_s > 0");
      if (ds[i]["release"]) d.release = r.boolean(ds[i]["release"], w + ".release");
      if (ds[i]["require_grasped"]) d.require_grasped = r.boolean(ds[i]["require_grasped"], w + ".require_grasped");
      const YAML::Node wps = r.need(ds[i], "waypoints", w);
      if (!wps.IsSequence() || wps.size() == 0) r.fail(wps, w + ".waypoints", "expected a non-empty list");
      for (std::size_t j = 0; j < wps.size(); ++j) {
        const std::string ww = w + ".waypoints[" + std::to_string(j) + "]";
        r.only(wps[j], {"offset", "position", "yaw_deg", "euler_deg", "initial"}, ww);
        Waypoint p;
        if (wps[j]["initial"]) p.initial = r.boolean(wps[j]["initial"], ww + ".initial");
        if (p.initial && wps[j].size() != 1)
          r.fail(wps[j], ww, "'initial' (the pose the run began with) takes no other key");
        if (wps[j]["offset"]) p.offset = r.vec<3>(wps[j]["offset"], ww + ".offset");
        if (wps[j]["position"]) p.position = r.vec<3>(wps[j]["position"], ww + ".position");
        if (p.offset && p.position) r.fail(wps[j], ww, "give 'offset' or 'position', not both");
        if (wps[j]["yaw_deg"]) p.yaw = r.num(wps[j]["yaw_deg"], ww + ".yaw_deg") * kDeg;
        if (wps[j]["euler_deg"]) p.euler = r.vec<3>(wps[j]["euler_deg"], ww + ".euler_deg") * kDeg;
        if (p.euler && wps[j]["yaw_deg"]) r.fail(wps[j], ww, "give 'yaw_deg' or 'euler_deg', not both");
        d.waypoints.push_back(p);
      }
      t.disturbances.push_back(d);
    }
  }
  if (const YAML::Node c = root["disturbance_choice"]) {
    const std::string v = r.str(c, "disturbance_choice");
    if (v != "all" && v != "one_per_trial")
      r.fail(c, "disturbance_choice", "expected 'all' or 'one_per_trial', got '" + v + "'");
    t.one_disturbance_per_trial = v == "one_per_trial";
  }
  return t;
}

}  // namespace

Task parse_task(const std::string& yaml, const fs::path& dir) {
  const fs::path file = dir / "task.yaml";
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw TaskError(file.string() + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
  try {
    return read_task(root, dir, file);
  } catch (const YAML::Exception& e) {  // a conversion the checks above did not foresee: still the file's fault
    throw TaskError(file.string() + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

}  // namespace rekep::sim
