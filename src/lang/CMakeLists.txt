rekep_add_part(lang
  SOURCES syntax.cpp compiler.cpp tape.cpp program.cpp
  DEPS nlohmann_json::nlohmann_json)
