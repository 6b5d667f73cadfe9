# libFuzzer targets (clang, SURFEL_FUZZ=ON): the scene reader and the
# point/mesh importers, instrumented with ASan and UBSan. Run them through
# tests/fuzz/run.sh, which builds the seed corpora.
foreach(target fuzz_scene fuzz_mesh)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE surfel_model_io)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
