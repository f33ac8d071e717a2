# libFuzzer targets (clang only): configure with -DREKEP_FUZZ=ON and CXX=clang++; scripts/fuzz.sh runs them.
add_executable(fuzz_lang fuzz_lang.cpp
  ${PROJECT_SOURCE_DIR}/src/lang/syntax.cpp ${PROJECT_SOURCE_DIR}/src/lang/compiler.cpp
  ${PROJECT_SOURCE_DIR}/src/lang/tape.cpp ${PROJECT_SOURCE_DIR}/src/lang/program.cpp)
target_include_directories(fuzz_lang PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(fuzz_lang PRIVATE nlohmann_json::nlohmann_json)
target_compile_options(fuzz_lang PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -g)
target_link_options(fuzz_lang PRIVATE -fsanitize=fuzzer,address,undefined)
