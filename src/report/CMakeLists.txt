# The page a person looks at: report.html of a run folder (summary, log, overlay, program, video), built from
# the folder's files alone so `rekep report RUN_DIR` can rebuild it.
rekep_add_part(report
  SOURCES report.cpp svg.cpp
  DEPS nlohmann_json::nlohmann_json)
