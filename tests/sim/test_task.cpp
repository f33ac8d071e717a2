// The task loader: the shipped pen task loads with the values the brief asks for; bad files fail with the file,
// the key and the reason in the message.
#include <gtest/gtest.h>

#include "edited_task.hpp"
#include "sim/task.hpp"

namespace rekep::sim {
namespace {

namespace fs = std::filesystem;

const fs::path kPen = fs::path(REKEP_SOURCE_DIR) / "tasks" / "pen";

// A copy of the pen task with task.yaml's text passed through `edit`, removed when it goes out of scope.
testing::EditedTask edited_task(const std::string& name, const std::function<std::string(std::string)>& edit) {
  return testing::edited_task(kPen, name, edit);
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto i = s.find(from);
  EXPECT_NE(i, std::string::npos) << from;
  return i == std::string::npos ? s : s.replace(i, from.size(), to);
}

std::string load_error(const fs::path& dir) {
  try {
    load_task(dir);
  } catch (const TaskError& e) {
    return e.what();
  }
  return "";
}

TEST(Task, PenTaskLoads) {
  const Task t = load_task(kPen);
  EXPECT_EQ(t.instruction, "reorient the white pen and drop it upright into the black pen holder");
  ASSERT_EQ(t.objects.size(), 2u);
  EXPECT_EQ(t.object_index("pen"), 0);
  EXPECT_EQ(t.object_index("holder"), 1);
  ASSERT_EQ(t.keypoints.size(), 7u);
  EXPECT_EQ(t.keypoints[0].object, 0);
  EXPECT_EQ(t.keypoints[2].object, 1);
  // Keypoints 3..6 are the rim at 90°: their mean is the rim centre on the holder axis.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int i = 3; i < 7; ++i) mean += t.keypoints[i].local / 4;
  EXPECT_NEAR(mean.head<2>().norm(), 0.0, 1e-12);
  EXPECT_NEAR(mean.z(), 0.11, 1e-12);
  // Its criterion in the original single-condition form: one upright_in_container condition.
  ASSERT_EQ(t.success.size(), 1u);
  EXPECT_EQ(t.success[0].kind, ConditionKind::upright_in_container);
  EXPECT_EQ(t.success[0].name, "upright_in_container");
  EXPECT_EQ(t.success[0].frame, 1);
  EXPECT_TRUE(t.success[0].released);
  EXPECT_NEAR(t.success[0].max_tilt, 15 * M_PI / 180, 1e-12);
  EXPECT_EQ(t.disturbances.size(), 3u);
  EXPECT_TRUE(t.disturbances[1].release && t.disturbances[1].require_grasped);
  EXPECT_LT(t.workspace_min.z(), t.workspace_max.z());
  EXPECT_EQ(t.vlm_camera, "vlm");
  EXPECT_TRUE(fs::exists(t.scene));
  // Its config section: a mapping kept as YAML text for the config loader.
  EXPECT_NE(t.config_yaml.find("min_dist_bt_keypoints: 0.04"), std::string::npos) << t.config_yaml;
}

TEST(Task, MissingFileNamesIt) {
  const std::string e = load_error("/nonexistent/task");
  EXPECT_NE(e.find("/nonexistent/task/task.yaml"), std::string::npos) << e;
}

TEST(Task, MalformedYamlNamesLine) {
  const auto dir = edited_task("malformed", [](std::string s) { return s + "\nworkspace: [1, 2\n"; });
  const std::string e = load_error(dir);
  EXPECT_NE(e.find("malformed YAML"), std::string::npos) << e;
  EXPECT_NE(e.find("task.yaml:"), std::string::npos) << e;
}

TEST(Task, KeyThatIsNotANameIsAnErrorNotACrash) {
  // Found by fuzz_task: a list or mapping as a key threw yaml-cpp's bad conversion past the loader's checks.
  for (const std::string key : {"[a, b]", "{x: 1}"}) {
    const auto dir =
        edited_task("key", [&](std::string s) { return replace(s, "name: pen\n", "name: pen\n? " + key + "\n: 1\n"); });
    const std::string e = load_error(dir);
    EXPECT_NE(e.find("task.yaml"), std::string::npos) << e;
    EXPECT_NE(e.find("a key must be a name"), std::string::npos) << e;
  }
}

TEST(Task, SceneNameTheFileSystemRefusesIsNotFoundNotACrash) {
  // Found by fuzz_task: a scene name longer than a file name may be made std::filesystem::exists throw
  // (ENAMETOOLONG) past the loader's checks.
  const auto dir = edited_task("long_scene", [&](std::string s) {
    return replace(s, "scene: scene.xml", "scene: " + std::string(300, 'x') + ".xml");
  });
  const std::string e = load_error(dir);
  EXPECT_NE(e.find("task.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("scene"), std::string::npos) << e;
  EXPECT_NE(e.find("file not found"), std::string::npos) << e;
}

TEST(Task, BadValuesNameTheKey) {
  struct Case {
    std::string from, to, expect;
  };
  const std::vector<Case> cases = {
      {"min: [-0.45, -0.45, 0.692]", "min: [-0.45, -0.45]", "workspace.min"},
      {"min: [-0.45, -0.45, 0.692]", "min: [0.45, -0.45, 0.692]", "min[0] >= max"},
      {"{object: pen, position: [0, 0, -0.07]}", "{object: cup, position: [0, 0, -0.07]}", "unknown object 'cup'"},
      {"vlm_camera: vlm", "vlm_camera: nope", "camera 'nope'"},
      {"max_tilt_deg: 15", "max_tilt_deg: fifteen", "success.max_tilt_deg"},
      {"scene: scene.xml", "scene: missing.xml", "file not found"},
      {"name: pen\n", "name: pen\ncolour: red\n", "unknown key 'colour'"},
      {"start_s: 0.5", "start_s: -1", "start_s must be >= 0"},
      {"{initial: true}", "{initial: true, yaw_deg: 90}", "'initial' (the pose the run began with) takes no other key"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto dir =
        edited_task("bad" + std::to_string(i), [&](std::string s) { return replace(s, cases[i].from, cases[i].to); });
    const std::string e = load_error(dir);
    EXPECT_NE(e.find(cases[i].expect), std::string::npos) << "case " << i << ": " << e;
    EXPECT_NE(e.find("task.yaml"), std::string::npos) << e;
  }
  // The config section (the file's last) as a sequence instead of a mapping.
  const auto dir =
      edited_task("bad_config", [](std::string s) { return s.substr(0, s.find("\nconfig:")) + "\nconfig: [1, 2]\n"; });
  const std::string e = load_error(dir);
  EXPECT_NE(e.find("config: expected a mapping"), std::string::npos) << e;
  EXPECT_NE(e.find("task.yaml"), std::string::npos) << e;
}

}  // namespace
}  // namespace rekep::sim
