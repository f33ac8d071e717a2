rekep_add_test(test_lang SOURCES test_corpus.cpp test_semantics.cpp test_limits.cpp DEPS rekep::lang nlohmann_json::nlohmann_json)
