# One closed-loop run of a task (task -> environment -> IK -> agent -> run folder), shared by the command line,
# the tests and the Python module; and where the project's data (tasks/, configs/) is found at run time.
rekep_add_part(runner
  SOURCES data_path.cpp keypoints.cpp trial.cpp
  DEPS rekep::agent rekep::sim rekep::perception rekep::vlm rekep::lang rekep::robot rekep::config
       nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs)
# The last data root (data_path.hpp): the source tree, for a build tree that is not installed.
target_compile_definitions(rekep_runner PRIVATE REKEP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# An installed build finds its data in <prefix>/share/rekep (the second data root).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/tasks ${PROJECT_SOURCE_DIR}/configs DESTINATION share/rekep)
