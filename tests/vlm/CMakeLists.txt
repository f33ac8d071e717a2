rekep_add_test(test_vlm
  SOURCES test_client.cpp test_generator.cpp
  DEPS rekep::vlm rekep::lang PkgConfig::HTTPLIB OpenSSL::Crypto Threads::Threads ${OpenCV_LIBS})

# `rekep query` end to end: runs the built program (so it needs the whole app).
if(TARGET rekep)
  rekep_add_test(test_vlm_cli
    SOURCES test_cli.cpp
    DEPS rekep::vlm rekep::perception PkgConfig::HTTPLIB OpenSSL::Crypto Threads::Threads ${OpenCV_LIBS})
  add_dependencies(test_vlm_cli rekep)
  target_compile_definitions(test_vlm_cli PRIVATE REKEP_EXE="$<TARGET_FILE:rekep>")
  # `rekep run --auto`: a whole closed-loop run on the VLM's answer (seconds, not for the sanitizer pass).
  rekep_add_test(test_vlm_auto
    SOURCES test_auto.cpp
    DEPS PkgConfig::HTTPLIB OpenSSL::Crypto Threads::Threads nlohmann_json::nlohmann_json
    LABELS integration)
  add_dependencies(test_vlm_auto rekep)
  target_compile_definitions(test_vlm_auto PRIVATE REKEP_EXE="$<TARGET_FILE:rekep>")
endif()
