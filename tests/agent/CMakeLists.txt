# Algorithm 1 (agent::Agent) alone: a scripted FakeEnvironment instead of the simulator, so each run takes
# milliseconds and no MuJoCo world is built.
rekep_add_test(test_agent
  SOURCES fake_environment.cpp test_agent.cpp
  DEPS rekep::agent rekep::lang rekep::config nlohmann_json::nlohmann_json)
