#include "sim/renderer.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <opencv2/core.hpp>

namespace rekep::sim {

namespace {

// The process's surfaceless EGL display, initialised once (Mesa's EGL_MESA_platform_surfaceless).
EGLDisplay surfaceless_display() {
  static EGLDisplay dpy = [] {
    auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (!get_display) return EGL_NO_DISPLAY;
    EGLDisplay d = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    EGLint major = 0, minor = 0;
    if (d == EGL_NO_DISPLAY || !eglInitialize(d, &major, &minor)) return EGL_NO_DISPLAY;
    return d;
  }();
  return dpy;
}

std::string egl_error(const char* what) {
  char hex[16];
  std::snprintf(hex, sizeof hex, "0x%04x", static_cast<unsigned>(eglGetError()));
  return std::string("offscreen rendering unavailable: ") + what + " failed (EGL error " + hex +
         "; needs Mesa's EGL with the surfaceless platform: packages libegl-mesa0 libgl1-mesa-dri)";
}

}  // namespace

struct Renderer::Impl {
  mjModel* m = nullptr;
  EGLDisplay dpy = EGL_NO_DISPLAY;
  EGLContext ctx = EGL_NO_CONTEXT;
  mjvScene scn;
  mjvCamera cam;
  mjvOption opt;
  mjrContext con;
  bool scene_made = false, context_made = false;
  int max_w = 0, max_h = 0;
  std::vector<int> geom_object;
  std::vector<unsigned char> rgb;
  std::vector<float> depth;

  void make_current() {
    if (!eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) throw RenderError(egl_error("eglMakeCurrent"));
  }
};

Renderer::Renderer(mjModel* m, int max_width, int max_height, std::vector<int> geom_object)
    : impl_(std::make_unique<Impl>()) {
  Impl& r = *impl_;
  r.m = m;
  r.geom_object = std::move(geom_object);
  if (int(r.geom_object.size()) != m->ngeom)
    throw RenderError("Renderer: geom_object has " + std::to_string(r.geom_object.size()) + " entries, model has " +
                      std::to_string(m->ngeom) + " geoms");
  r.dpy = surfaceless_display();
  if (r.dpy == EGL_NO_DISPLAY) throw RenderError(egl_error("eglGetPlatformDisplayEXT(surfaceless)/eglInitialize"));
  const EGLint attr[] = {EGL_RED_SIZE,
                         8,
                         EGL_GREEN_SIZE,
                         8,
                         EGL_BLUE_SIZE,
                         8,
                         EGL_ALPHA_SIZE,
                         8,
                         EGL_DEPTH_SIZE,
                         24,
                         EGL_STENCIL_SIZE,
                         8,
                         EGL_COLOR_BUFFER_TYPE,
                         EGL_RGB_BUFFER,
                         EGL_SURFACE_TYPE,
                         EGL_PBUFFER_BIT,
                         EGL_RENDERABLE_TYPE,
                         EGL_OPENGL_BIT,
                         EGL_NONE};
  EGLConfig cfg;
  EGLint n = 0;
  if (!eglChooseConfig(r.dpy, attr, &cfg, 1, &n) || n < 1) throw RenderError(egl_error("eglChooseConfig"));
  if (!eglBindAPI(EGL_OPENGL_API)) throw RenderError(egl_error("eglBindAPI(OpenGL)"));
  r.ctx = eglCreateContext(r.dpy, cfg, EGL_NO_CONTEXT, nullptr);
  if (r.ctx == EGL_NO_CONTEXT) throw RenderError(egl_error("eglCreateContext"));
  r.make_current();

  r.max_w = std::max(max_width, 16);
  r.max_h = std::max(max_height, 16);
  m->vis.global.offwidth = std::max(m->vis.global.offwidth, r.max_w);
  m->vis.global.offheight = std::max(m->vis.global.offheight, r.max_h);
  mjv_defaultScene(&r.scn);
  mjv_defaultCamera(&r.cam);
  mjv_defaultOption(&r.opt);
  r.opt.geomgroup[3] = 1;  // the Panda's collision primitives (group 3) are its only geometry: draw them
  mjr_defaultContext(&r.con);
  mjv_makeScene(m, &r.scn, 2000);
  r.scene_made = true;
  mjr_makeContext(m, &r.con, mjFONTSCALE_100);
  r.context_made = true;
  mjr_setBuffer(mjFB_OFFSCREEN, &r.con);
  if (r.con.currentBuffer != mjFB_OFFSCREEN)
    throw RenderError("offscreen rendering unavailable: no offscreen framebuffer");
  r.rgb.resize(std::size_t(r.max_w) * r.max_h * 3);
  r.depth.resize(std::size_t(r.max_w) * r.max_h);
}

Renderer::~Renderer() {
  Impl& r = *impl_;
  if (r.ctx != EGL_NO_CONTEXT) {
    eglMakeCurrent(r.dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, r.ctx);
    if (r.context_made) mjr_freeContext(&r.con);
    if (r.scene_made) mjv_freeScene(&r.scn);
    eglMakeCurrent(r.dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(r.dpy, r.ctx);
  }
}

perception::Intrinsics Renderer::intrinsics(const mjModel* m, int camera_id, int width, int height) {
  return perception::Intrinsics::from_fovy(width, height, m->cam_fovy[camera_id] * M_PI / 180.0);
}

Eigen::Isometry3d Renderer::world_from_camera(const mjData* d, int camera_id) {
  // MuJoCo's camera frame: x right, y up, looking along −z. OpenCV's: y down, z forward = diag(1, −1, −1).
  Eigen::Matrix3d R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R(i, j) = d->cam_xmat[9 * camera_id + 3 * i + j];
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R * Eigen::Vector3d(1, -1, -1).asDiagonal();
  T.translation() =
      Eigen::Vector3d(d->cam_xpos[3 * camera_id], d->cam_xpos[3 * camera_id + 1], d->cam_xpos[3 * camera_id + 2]);
  return T;
}

perception::CameraFrame Renderer::render(const mjData* d, int camera_id, int width, int height, bool segmentation) {
  Impl& r = *impl_;
  if (camera_id < 0 || camera_id >= r.m->ncam)
    throw RenderError("render: camera id " + std::to_string(camera_id) + " out of range (model has " +
                      std::to_string(r.m->ncam) + " cameras)");
  if (width < 1 || height < 1 || width > r.max_w || height > r.max_h)
    throw RenderError("render: " + std::to_string(width) + "x" + std::to_string(height) + " exceeds the renderer's " +
                      std::to_string(r.max_w) + "x" + std::to_string(r.max_h));
  r.make_current();
  perception::CameraFrame f;
  const char* name = mj_id2name(r.m, mjOBJ_CAMERA, camera_id);
  f.camera = name ? name : "camera" + std::to_string(camera_id);
  f.intrinsics = intrinsics(r.m, camera_id, width, height);
  f.world_from_camera = world_from_camera(d, camera_id);
  f.time = d->time;

  r.cam.type = mjCAMERA_FIXED;
  r.cam.fixedcamid = camera_id;
  const mjrRect vp = {0, 0, width, height};
  // mjv_updateScene takes a non-const mjData (it does not modify it for a fixed camera).
  mjData* dm = const_cast<mjData*>(d);
  r.scn.flags[mjRND_SEGMENT] = 0;
  r.scn.flags[mjRND_IDCOLOR] = 0;
  mjv_updateScene(r.m, dm, &r.opt, nullptr, &r.cam, mjCAT_ALL, &r.scn);
  mjr_render(vp, &r.scn, &r.con);
  mjr_readPixels(r.rgb.data(), r.depth.data(), vp, &r.con);

  // GL rows are bottom-up: flip. Depth buffer [0, 1] → metric z: zn zf / (zf − d (zf − zn)).
  const double ext = r.m->stat.extent, zn = r.m->vis.map.znear * ext, zf = r.m->vis.map.zfar * ext;
  f.rgb.create(height, width, CV_8UC3);
  f.depth.create(height, width, CV_32FC1);
  for (int v = 0; v < height; ++v) {
    const int src = height - 1 - v;
    std::memcpy(f.rgb.ptr<unsigned char>(v), &r.rgb[std::size_t(src) * width * 3], std::size_t(width) * 3);
    const float* dsrc = &r.depth[std::size_t(src) * width];
    float* ddst = f.depth.ptr<float>(v);
    for (int u = 0; u < width; ++u) {
      const double z = dsrc[u];
      ddst[u] = z >= 1.0 - 1e-7 ? 0.0f : static_cast<float>(zn * zf / (zf - z * (zf - zn)));
    }
  }

  if (segmentation) {
    r.scn.flags[mjRND_SEGMENT] = 1;
    r.scn.flags[mjRND_IDCOLOR] = 1;
    mjv_updateScene(r.m, dm, &r.opt, nullptr, &r.cam, mjCAT_ALL, &r.scn);
    mjr_render(vp, &r.scn, &r.con);
    mjr_readPixels(r.rgb.data(), nullptr, vp, &r.con);
    r.scn.flags[mjRND_SEGMENT] = 0;
    r.scn.flags[mjRND_IDCOLOR] = 0;
    // Colour = segid + 1 of the scene geom drawn there; map it to that geom's object.
    std::vector<int> seg_object(std::size_t(r.scn.ngeom) + 1, -1);
    for (int i = 0; i < r.scn.ngeom; ++i) {
      const mjvGeom& g = r.scn.geoms[i];
      if (g.segid < 0 || g.segid >= r.scn.ngeom) continue;
      if (g.objtype == mjOBJ_GEOM && g.objid >= 0 && g.objid < r.m->ngeom)
        seg_object[std::size_t(g.segid) + 1] = r.geom_object[g.objid];
    }
    f.segmentation.create(height, width, CV_32SC1);
    for (int v = 0; v < height; ++v) {
      const unsigned char* src = &r.rgb[std::size_t(height - 1 - v) * width * 3];
      int* dst = f.segmentation.ptr<int>(v);
      for (int u = 0; u < width; ++u) {
        const int id = src[3 * u] | (src[3 * u + 1] << 8) | (src[3 * u + 2] << 16);
        dst[u] = id > 0 && id <= r.scn.ngeom ? seg_object[id] : -1;
      }
    }
  }
  return f;
}

}  // namespace rekep::sim
