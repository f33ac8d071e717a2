// MujocoEnv, cameras: offscreen rendering, captures, stills and video (the parts: mujoco_env_impl.hpp).
#include "sim/mujoco_env_impl.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace rekep::sim {

using namespace internal;
namespace fs = std::filesystem;

Renderer& MujocoEnv::Impl::render() {
  if (!renderer) {
    int w = cfg.video_width, h = cfg.video_height;
    for (const TaskCamera& c : task.cameras) {
      w = std::max(w, c.width);
      h = std::max(h, c.height);
    }
    // Segmentation ids: objects by index, a cloth as one mask (id num_ids() + its index: a proposal marks the
    // garment, not each 5 cm node), the arms' geoms perception::kRobotSegment, the rest -1.
    std::vector<int> segment = geom_object;
    for (int g = 0; g < m()->ngeom; ++g)
      if (node_of(geom_object[g]) >= 0) segment[g] = num_ids() + cloth_nodes[node_of(geom_object[g])].cloth;
    for (int g = 0; g < m()->ngeom; ++g)
      for (const Arm& arm : arms)
        if (in_subtree(m(), m()->geom_bodyid[g], arm.base_body)) segment[g] = perception::kRobotSegment;
    renderer = std::make_unique<Renderer>(m(), w, h, std::move(segment));
  }
  return *renderer;
}

int MujocoEnv::Impl::camera(const std::string& name) const {
  const int c = mj_name2id(m(), mjOBJ_CAMERA, name.c_str());
  if (c < 0) {
    std::string names;
    for (int i = 0; i < m()->ncam; ++i)
      names += std::string(names.empty() ? "" : ", ") + mj_id2name(m(), mjOBJ_CAMERA, i);
    throw std::invalid_argument("unknown camera '" + name + "' (the scene has: " + names + ")");
  }
  return c;
}

std::pair<int, int> MujocoEnv::Impl::resolution(int cam) const {
  for (std::size_t i = 0; i < camera_ids.size(); ++i)
    if (camera_ids[i] == cam) return {task.cameras[i].width, task.cameras[i].height};
  return {640, 480};
}

cv::Mat MujocoEnv::Impl::frame_of_copy(int cam, int width, int height) {
  // Rendered from a copy of the state: computing anything on `d` between steps (mj_forward's solver warm
  // start, the kinematics the grasp checks read) would make a recorded run drift from the same run unrecorded.
  if (!video_data) video_data = mj_makeData(m());
  mj_copyData(video_data, m(), d);
  mj_kinematics(m(), video_data);
  mj_comPos(m(), video_data);
  mj_camlight(m(), video_data);
  const perception::CameraFrame f = render().render(video_data, cam, width, height, false);
  cv::Mat bgr;
  cv::cvtColor(f.rgb, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

void MujocoEnv::Impl::write_video_frame() {
  video.write(frame_of_copy(video_camera, cfg.video_width, cfg.video_height));
}

std::vector<perception::CameraFrame> MujocoEnv::capture(const std::vector<std::string>& cameras) {
  Impl& s = *impl_;
  std::vector<int> ids;
  if (cameras.empty())
    for (int c = 0; c < s.m()->ncam; ++c) ids.push_back(c);
  for (const std::string& n : cameras) ids.push_back(s.camera(n));
  mj_forward(s.m(), s.d);
  std::vector<perception::CameraFrame> frames;
  for (int c : ids) {
    const auto [w, h] = s.resolution(c);
    frames.push_back(s.render().render(s.d, c, w, h, true));
  }
  return frames;
}

VideoFile MujocoEnv::start_video(const fs::path& mp4, const std::string& camera) {
  Impl& s = *impl_;
  s.video_camera = s.camera(camera.empty() ? s.task.record_camera : camera);
  s.render();
  // Browser-playable first (H.264 in MP4, then VP9 in WebM); MPEG-4 Part 2 only when neither encoder exists.
  struct Candidate {
    const char* fourcc;
    const char* extension;
    const char* description;
  };
  static constexpr Candidate kCandidates[] = {
      {"avc1", ".mp4", "H.264 (avc1) in MP4"},
      {"VP90", ".webm", "VP9 in WebM"},
      {"mp4v", ".mp4", "MPEG-4 Part 2 (mp4v) in MP4, which browsers do not play"}};
  std::string tried;
  for (const Candidate& c : kCandidates) {
    fs::path file = mp4;
    file.replace_extension(c.extension);
    const char* f = c.fourcc;
    s.video.open(file.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc(f[0], f[1], f[2], f[3]), s.cfg.video_fps,
                 cv::Size(s.cfg.video_width, s.cfg.video_height));
    if (s.video.isOpened()) {
      s.next_frame = s.d->time;
      std::string note = c.description;
      if (!tried.empty()) note += " (OpenCV's FFmpeg backend has no encoder for " + tried + ")";
      return {file, c.fourcc, note};
    }
    fs::remove(file);  // a failed open may leave an empty file behind
    tried += (tried.empty() ? "" : ", ") + std::string(c.description);
  }
  throw std::runtime_error(mp4.string() +
                           ": cannot open a video file for writing: OpenCV's FFmpeg backend has "
                           "no encoder for " +
                           tried);
}

perception::CameraFrame MujocoEnv::render(const std::string& camera, int width, int height, bool segmentation) {
  Impl& s = *impl_;
  const int c = s.camera(camera);
  mj_forward(s.m(), s.d);
  return s.render().render(s.d, c, width, height, segmentation);
}

void MujocoEnv::stop_video() { impl_->video.release(); }

void MujocoEnv::save_still(const fs::path& image, int width, int height, const std::string& camera) {
  Impl& s = *impl_;
  const cv::Mat bgr = s.frame_of_copy(s.camera(camera.empty() ? s.task.record_camera : camera), width, height);
  std::error_code ec;
  fs::create_directories(image.parent_path(), ec);
  if (!cv::imwrite(image.string(), bgr, {cv::IMWRITE_JPEG_QUALITY, 85}))
    throw std::runtime_error(image.string() + ": cannot write the image");
}

void MujocoEnv::save_png(const std::string& camera, const fs::path& png) {
  const perception::CameraFrame f = capture({camera}).front();
  cv::Mat bgr;
  cv::cvtColor(f.rgb, bgr, cv::COLOR_RGB2BGR);
  if (!cv::imwrite(png.string(), bgr)) throw std::runtime_error(png.string() + ": cannot write the PNG");
}

}  // namespace rekep::sim
