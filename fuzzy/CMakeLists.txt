# frameplan_fuzzy: the thesis's Mamdani selection engine (docs/design.md decision 7).
# Terms, operators, rules, FCL reader/writer, compiled engine, explanation, hysteresis.
# Uses nothing else of ours; nlohmann-json only inside src/ (explanations as JSON).
add_library(frameplan_fuzzy
  src/errors.cpp
  src/terms.cpp
  src/operators.cpp
  src/knowledge_base.cpp
  src/fcl_lexer.cpp
  src/fcl_reader.cpp
  src/fcl_variables.cpp
  src/fcl_rules.cpp
  src/fcl_writer.cpp
  src/fll.cpp
  src/fis.cpp
  src/engine.cpp
  src/engine_compile.cpp
  src/engine_evaluate.cpp
  src/engine_explain.cpp
  src/defuzzify.cpp
  src/defuzzify_exact.cpp
  src/defuzzify_table.cpp
  src/explanation.cpp
  src/hysteresis.cpp
  src/selector.cpp)
target_include_directories(frameplan_fuzzy PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_compile_features(frameplan_fuzzy PUBLIC cxx_std_20)
target_link_libraries(frameplan_fuzzy
  PRIVATE nlohmann_json::nlohmann_json
  PUBLIC frameplan_options)

# With the libFuzzer target (scripts/fuzz.sh, clang): instrument the library for coverage
# feedback and the sanitizers, so the fuzzer sees inside the reader.
if(FRAMEPLAN_BUILD_FUZZERS)
  target_compile_options(frameplan_fuzzy PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
  target_link_options(frameplan_fuzzy PUBLIC -fsanitize=address,undefined)
endif()
