find_package(GTest REQUIRED)
include(GoogleTest)

set(HINFDOB_SDPLIB_DIR "${CMAKE_SOURCE_DIR}/tests/data/sdplib")

# hinfdob_test(NAME LAYER sources...): a test binary linked with the layer it tests
# (and what that layer uses; lmi_tests also lft, whose H-inf norm cross-checks an LMI), no more.
function(hinfdob_test name layer)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ${layer} nlohmann_json::nlohmann_json GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    HINFDOB_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    HINFDOB_SDPLIB_DIR="${HINFDOB_SDPLIB_DIR}"
    HINFDOB_BINARY="$<TARGET_FILE:hinfdob>")
  target_compile_options(${name} PRIVATE ${HINFDOB_WARNINGS})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

hinfdob_test(lft_tests hinfdob::lft
  lft/polynomial_test.cpp
  lft/transfer_function_test.cpp
  lft/interconnect_test.cpp
  lft/freq_response_test.cpp
  lft/analysis_test.cpp
  lft/hinf_norm_test.cpp
  lft/margins_test.cpp
  lft/robustness_test.cpp
  lft/discretize_test.cpp
  lft/identification_test.cpp)
hinfdob_test(io_tests hinfdob::io io/spec_test.cpp io/cli_test.cpp io/airframes_test.cpp io/continuous_test.cpp io/ulog_test.cpp io/header_test.cpp io/analysis_cli_test.cpp io/sweep_test.cpp io/hostile_input_test.cpp
  io/robust_cli_test.cpp io/report_test.cpp io/report_browser_test.cpp)
add_dependencies(io_tests hinfdob)
target_compile_definitions(io_tests PRIVATE HINFDOB_TEST_OUTPUT_DIR="${CMAKE_BINARY_DIR}/tests")
hinfdob_test(lmi_tests "hinfdob::lmi;hinfdob::lft" lmi/sdpa_io_test.cpp lmi/sdp_solver_test.cpp lmi/lmi_model_test.cpp lmi/barrier_oracle_test.cpp
             lmi/newton_test.cpp lmi/primal_dual_system_test.cpp)
hinfdob_test(synth_tests hinfdob::io synth/generalized_plant_test.cpp synth/hinf_synthesis_test.cpp synth/dob_analysis_test.cpp synth/simulation_test.cpp
  synth/high_order_test.cpp synth/lower_bound_test.cpp synth/design_test.cpp
  synth/robustness_test.cpp synth/gamma_path_test.cpp)

# Fuzz harnesses (tests/fuzz/fuzz_<name>.cpp). With HINFDOB_FUZZ (clang) each is
# a libFuzzer binary for `make fuzz`; otherwise each is linked with a plain
# driver and runs its regression corpus (tests/fuzz/corpus/<name>/) in ctest.
foreach(h spec sdpa baseline result grid ulog)
  if(HINFDOB_FUZZ)
    add_executable(fuzz_${h} fuzz/fuzz_${h}.cpp)
    target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${h} fuzz/fuzz_${h}.cpp fuzz/regression_main.cpp)
    add_test(NAME Fuzz.${h}CorpusRunsClean COMMAND fuzz_${h} ${CMAKE_SOURCE_DIR}/tests/fuzz/corpus/${h})
  endif()
  target_link_libraries(fuzz_${h} PRIVATE hinfdob_io)
  target_include_directories(fuzz_${h} PRIVATE ${CMAKE_SOURCE_DIR}/tests/fuzz)
  target_compile_options(fuzz_${h} PRIVATE ${HINFDOB_WARNINGS})
endforeach()

find_package(benchmark REQUIRED)
add_executable(hinfdob_bench bench/sdp_bench.cpp bench/nlp_sdp_experiment.cpp)
target_link_libraries(hinfdob_bench PRIVATE hinfdob_io benchmark::benchmark PkgConfig::IPOPT)
target_include_directories(hinfdob_bench PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(hinfdob_bench PRIVATE HINFDOB_SDPLIB_DIR="${HINFDOB_SDPLIB_DIR}" HINFDOB_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_compile_options(hinfdob_bench PRIVATE ${HINFDOB_WARNINGS})

add_executable(hinfdob_identify_bench bench/identify_bench.cpp)
target_link_libraries(hinfdob_identify_bench PRIVATE hinfdob_lft)
target_include_directories(hinfdob_identify_bench PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(hinfdob_identify_bench PRIVATE HINFDOB_BINARY="$<TARGET_FILE:hinfdob>")
target_compile_options(hinfdob_identify_bench PRIVATE ${HINFDOB_WARNINGS})
add_dependencies(hinfdob_identify_bench hinfdob)

add_executable(hinfdob_highorder_bench bench/high_order_bench.cpp)
target_link_libraries(hinfdob_highorder_bench PRIVATE hinfdob_io benchmark::benchmark)
target_include_directories(hinfdob_highorder_bench PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(hinfdob_highorder_bench PRIVATE HINFDOB_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_compile_options(hinfdob_highorder_bench PRIVATE ${HINFDOB_WARNINGS})

# The installed package, used by a separate project (find_package(hinfdob CONFIG)).
add_test(NAME Install.ConsumerFindsThePackageAndDesignsTheExample
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/install/run.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR}
                 "$<$<BOOL:${HINFDOB_SANITIZE}>:-fsanitize=address,undefined>")
