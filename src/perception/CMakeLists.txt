rekep_add_part(perception
  SOURCES camera.cpp features.cpp rigid_tracker.cpp dinov2.cpp clustering.cpp proposal.cpp tracker.cpp depth_fusion.cpp
          synthetic_scene.cpp
  DEPS rekep::math rekep::scene Eigen3::Eigen ${OpenCV_LIBS})
