#include "runner/keypoints.hpp"

#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace rekep::runner {

const char* KeypointChoice::name(Source s) {
  switch (s) {
    case task: return "task";
    case folder: return "folder";
    case folder_snapped: return "folder_snapped";
  }
  return "?";
}

KeypointChoice choose_keypoints(sim::MujocoEnv& env, const std::optional<math::Points3>& folder, double tolerance) {
  KeypointChoice c;
  if (!folder) {
    c.positions = env.annotated_keypoints();
    return c;
  }
  // Registering measures each point's nearest object surface; the run registers its choice afterwards.
  const math::Points3 snapped = env.register_keypoints(*folder);
  double worst = 0;
  for (Eigen::Index i = 0; i < folder->rows(); ++i) {
    c.folder_distance.push_back((snapped.row(i) - folder->row(i)).norm());
    worst = std::max(worst, c.folder_distance.back());
  }
  if (worst <= tolerance) {
    c.source = KeypointChoice::folder;
    c.positions = snapped;
    return c;
  }
  std::ostringstream far;
  far << std::fixed << std::setprecision(1);
  for (std::size_t i = 0; i < c.folder_distance.size(); ++i)
    if (c.folder_distance[i] > tolerance)
      far << (far.tellp() > 0 ? ", " : "") << i << ": " << 100 * c.folder_distance[i] << " cm";
  std::ostringstream m;
  m << "the program folder's keypoints (metadata.json init_keypoint_positions) are not of this scene: "
    << "keypoint(s) farther than " << 100 * tolerance << " cm from its surfaces (" << far.str() << "); ";
  const math::Points3 annotated = env.annotated_keypoints();
  if (annotated.rows() == folder->rows()) {
    c.source = KeypointChoice::task;
    c.positions = annotated;
    m << "using the task's " << annotated.rows() << " annotated keypoints instead";
  } else {
    c.source = KeypointChoice::folder_snapped;
    c.positions = snapped;
    m << "the task annotates " << annotated.rows() << " keypoints, the folder " << folder->rows()
      << ": the folder's are snapped onto this scene's nearest surfaces (moved by the distances above)";
  }
  c.notice = m.str();
  return c;
}

}  // namespace rekep::runner
