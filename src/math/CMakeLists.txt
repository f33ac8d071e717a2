rekep_add_part(math
  SOURCES pose.cpp bounds.cpp sampling.cpp spline.cpp
  DEPS Eigen3::Eigen)
