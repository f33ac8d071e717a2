# Algorithm 1: the closed loop over an Environment (the simulator or a real robot).
rekep_add_part(agent
  SOURCES agent.cpp perceived_environment.cpp run_log.cpp
  DEPS rekep::lang rekep::solve rekep::robot rekep::scene rekep::perception rekep::config nlohmann_json::nlohmann_json)
