rekep_add_part(scene
  SOURCES esdf.cpp
  DEPS rekep::math Eigen3::Eigen)
