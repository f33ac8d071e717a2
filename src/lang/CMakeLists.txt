rekep_add_part(lang
  SOURCES syntax.cpp syntax_lexer.cpp compiler.cpp compiler_graph.cpp compiler_checker.cpp compiler_broadcast.cpp
          compiler_indexing.cpp compiler_numpy.cpp compiler_eval.cpp compiler_exec.cpp tape.cpp program.cpp inputs.cpp
  DEPS nlohmann_json::nlohmann_json)
