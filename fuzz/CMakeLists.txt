# libFuzzer targets (clang only): configure with -DREKEP_FUZZ=ON and CXX=clang++; scripts/fuzz.sh runs them.
# The language's sources are rekep_lang's own, compiled again here with the fuzzer's instrumentation.
get_target_property(lang_sources rekep_lang SOURCES)
list(TRANSFORM lang_sources PREPEND ${PROJECT_SOURCE_DIR}/src/lang/)
add_executable(fuzz_lang fuzz_lang.cpp ${lang_sources})
target_include_directories(fuzz_lang PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(fuzz_lang PRIVATE nlohmann_json::nlohmann_json)
target_compile_options(fuzz_lang PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -g)
target_link_options(fuzz_lang PRIVATE -fsanitize=fuzzer,address,undefined)
