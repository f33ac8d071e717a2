# libFuzzer targets (clang only): configure with -DREKEP_FUZZ=ON and CXX=clang++; scripts/fuzz.sh runs them.
# One target a parser of outside input. The parser's own sources (a part's, or single files of one) are compiled
# again here with the fuzzer's instrumentation, so coverage guides the search inside them; their dependencies
# (Debian's libraries) link as they are.
set(fuzz_flags -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -g)

# The language's sources, instrumented once for the three targets that read programs.
get_target_property(lang_sources rekep_lang SOURCES)
list(TRANSFORM lang_sources PREPEND ${PROJECT_SOURCE_DIR}/src/lang/)
add_library(fuzz_lang_objects OBJECT ${lang_sources})
target_include_directories(fuzz_lang_objects PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(fuzz_lang_objects PRIVATE nlohmann_json::nlohmann_json)
target_compile_options(fuzz_lang_objects PRIVATE ${fuzz_flags})

# rekep_add_fuzzer(NAME [LANG] SOURCES ... DEPS ...): NAME.cpp plus SOURCES (paths under src/); LANG links the
# instrumented language.
function(rekep_add_fuzzer name)
  cmake_parse_arguments(F "LANG" "" "SOURCES;DEPS" ${ARGN})
  list(TRANSFORM F_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/src/)
  add_executable(${name} ${name}.cpp ${F_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${name} PRIVATE nlohmann_json::nlohmann_json ${F_DEPS})
  if(F_LANG)
    target_link_libraries(${name} PRIVATE fuzz_lang_objects)
  endif()
  target_compile_options(${name} PRIVATE ${fuzz_flags})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endfunction()

# A VLM answer: parsed, checked, compiled and evaluated.
rekep_add_fuzzer(fuzz_lang LANG)
# A program folder in the reference's layout (metadata.json + constraint files) and its init_keypoint_positions.
rekep_add_fuzzer(fuzz_folder LANG SOURCES runner/folder_keypoints.cpp DEPS Eigen3::Eigen)
# `rekep check --inputs` JSON.
rekep_add_fuzzer(fuzz_inputs SOURCES lang/inputs.cpp)
# A --config YAML file (every part's settings, range checks).
rekep_add_fuzzer(fuzz_config SOURCES config/config.cpp DEPS yaml-cpp Eigen3::Eigen)
# A task.yaml.
rekep_add_fuzzer(fuzz_task SOURCES sim/task.cpp DEPS yaml-cpp Eigen3::Eigen)
# What a chat-completions server sends (server-sent events, a whole completion's JSON) and the answer extractor
# (the reference's metadata lines and function groups).
rekep_add_fuzzer(fuzz_vlm LANG SOURCES vlm/stream.cpp vlm/cache.cpp
                 DEPS Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs)
