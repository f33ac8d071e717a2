rekep_add_test(test_perception
  SOURCES test_features.cpp test_proposal.cpp test_tracker.cpp test_rigid_tracker.cpp test_depth_fusion.cpp
  DEPS rekep::perception)
