# One closed-loop run of a task (task -> environment -> IK -> agent -> run folder), shared by the command line,
# the tests and the Python module; and where tasks are found at run time (data_path.hpp, over robot's lookup).
rekep_add_part(runner
  SOURCES data_path.cpp keypoints.cpp folder_keypoints.cpp trial.cpp
  DEPS rekep::agent rekep::report rekep::sim rekep::perception rekep::vlm rekep::lang rekep::robot rekep::config
       nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs)
# An installed build finds its data in <prefix>/share/rekep (robot/data_path.hpp).
install(DIRECTORY ${PROJECT_SOURCE_DIR}/tasks ${PROJECT_SOURCE_DIR}/configs DESTINATION ${CMAKE_INSTALL_DATADIR}/rekep
        COMPONENT runtime)
