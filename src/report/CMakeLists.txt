# The page a person looks at: report.html of a run folder (summary, log, overlay, stills, program, video) and of
# eval and suite folders, built from the folders' files alone so `rekep report DIR` can rebuild it.
rekep_add_part(report
  SOURCES report.cpp svg.cpp
  DEPS rekep::math nlohmann_json::nlohmann_json)
