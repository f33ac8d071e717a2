rekep_add_part(scene
  SOURCES esdf.cpp primitive.cpp
  DEPS rekep::math Eigen3::Eigen)
