# The MuJoCo simulation: task files, the pen-in-holder world as agent::Environment, offscreen cameras, video.
rekep_add_part(sim
  SOURCES task.cpp cloth.cpp renderer.cpp mujoco_env.cpp mujoco_env_scene.cpp mujoco_env_control.cpp
          mujoco_env_grasp.cpp mujoco_env_disturb.cpp mujoco_env_success.cpp mujoco_env_video.cpp
  DEPS rekep::robot rekep::perception rekep::scene rekep::math Eigen3::Eigen mujoco::mujoco OpenGL::EGL yaml-cpp
       opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio)
