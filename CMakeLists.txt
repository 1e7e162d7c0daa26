cmake_minimum_required(VERSION 3.18)
project(hinfdob VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
find_package(Threads REQUIRED)
# LAPACK's Cholesky (dpotrf) for the primal-dual phase's Schur complement: OpenBLAS's is 2x
# Eigen's at m = 1080 (docs/benchmarks.md).
find_package(LAPACK REQUIRED)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(HINFDOB_WARNINGS -Wall -Wextra)

# make sanitize: every target with AddressSanitizer and UndefinedBehaviorSanitizer,
# UB fatal (a report fails the test that triggered it).
option(HINFDOB_SANITIZE "Build with -fsanitize=address,undefined" OFF)
# make fuzz (clang): every target instrumented for libFuzzer, with ASan and UBSan;
# tests/ then builds the harnesses tests/fuzz/fuzz_<name> as libFuzzer binaries.
option(HINFDOB_FUZZ "Build the libFuzzer harnesses (needs clang)" OFF)
if(HINFDOB_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(HINFDOB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# lft/: discrete LTI models. Depends on Eigen only.
add_library(hinfdob_lft STATIC
  lft/polynomial.cpp
  lft/state_space.cpp
  lft/transfer_function.cpp
  lft/interconnect.cpp
  lft/freq_response.cpp
  lft/analysis.cpp
  lft/hinf_norm.cpp
  lft/margins.cpp
  lft/sos.cpp
  lft/discretize.cpp
  lft/identification.cpp
  lft/modal_form.cpp
  lft/robustness.cpp
  lft/pid.cpp)
target_include_directories(hinfdob_lft PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/hinfdob>)
target_link_libraries(hinfdob_lft PUBLIC Eigen3::Eigen)
target_compile_options(hinfdob_lft PRIVATE ${HINFDOB_WARNINGS})

# lmi/: SDP problems, the LMI modeling layer, the Ipopt-based solver. Knows nothing of control.
add_library(hinfdob_lmi STATIC
  lmi/sdp_problem.cpp
  lmi/sdpa_io.cpp
  lmi/barrier_oracle.cpp
  lmi/primal_dual.cpp
  lmi/primal_dual_system.cpp
  lmi/newton.cpp
  lmi/dense_lapack.cpp
  lmi/ipopt_stage.cpp
  lmi/phase_one.cpp
  lmi/barrier_path.cpp
  lmi/sizing.cpp
  lmi/sdp_trace.cpp
  lmi/sdp_solver.cpp
  lmi/lmi_model.cpp)
target_include_directories(hinfdob_lmi PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/hinfdob>)
target_link_libraries(hinfdob_lmi PUBLIC Eigen3::Eigen PRIVATE PkgConfig::IPOPT LAPACK::LAPACK)
target_compile_options(hinfdob_lmi PRIVATE ${HINFDOB_WARNINGS})

# synth/: the DOB problem. Uses lft/ and lmi/.
add_library(hinfdob_synth STATIC
  synth/options.cpp
  synth/generalized_plant.cpp
  synth/hinf_synthesis.cpp
  synth/synthesis_common.cpp
  synth/change_of_variables.cpp
  synth/observer_lmi.cpp
  synth/gamma_path.cpp
  synth/lower_bound.cpp
  synth/dob_parts.cpp
  synth/dob_analysis.cpp
  synth/simulation.cpp
  synth/robustness.cpp
  synth/family_hover.cpp
  synth/float32_check.cpp
  synth/header_plan.cpp
  synth/design.cpp)
target_link_libraries(hinfdob_synth PUBLIC hinfdob_lft hinfdob_lmi Threads::Threads)
target_compile_options(hinfdob_synth PRIVATE ${HINFDOB_WARNINGS})

# io/: the boundary: file formats (format/), the C header (codegen/), reports and plots
# (report/), the sweep's process pool (sweep/); the command line (cli/) is the executable.
add_library(hinfdob_io STATIC
  io/format/json_path.cpp
  io/format/spec.cpp
  io/format/result.cpp
  io/format/staged_dir.cpp
  io/log/ulog.cpp
  io/log/csv_log.cpp
  io/log/signals.cpp
  io/codegen/c_header.cpp
  io/report/report.cpp
  io/report/plot.cpp
  io/report/html.cpp
  io/report/report_sections.cpp
  io/report/bode.cpp
  io/report/check.cpp
  io/report/simulation_report.cpp
  io/sweep/sweep.cpp)
target_link_libraries(hinfdob_io PUBLIC hinfdob_synth nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE OpenSSL::Crypto PkgConfig::PLPLOT)
target_compile_definitions(hinfdob_io PUBLIC HINFDOB_VERSION="${PROJECT_VERSION}")
target_compile_options(hinfdob_io PRIVATE ${HINFDOB_WARNINGS})

add_executable(hinfdob io/cli/main.cpp io/cli/common.cpp io/cli/report.cpp
  io/cli/plant.cpp io/cli/sdp.cpp io/cli/synth.cpp
  io/cli/bode.cpp io/cli/check.cpp io/cli/simulate.cpp io/cli/sweep.cpp io/cli/robust.cpp io/cli/identify.cpp)
target_link_libraries(hinfdob PRIVATE hinfdob_io CLI11::CLI11)
target_compile_options(hinfdob PRIVATE ${HINFDOB_WARNINGS})

# The package: hinfdob::lft, ::lmi, ::synth, ::io (static), their headers under
# include/hinfdob/<layer>/, the CLI, and hinfdobConfig.cmake for find_package.
foreach(layer lft lmi synth io)
  add_library(hinfdob::${layer} ALIAS hinfdob_${layer})
  set_target_properties(hinfdob_${layer} PROPERTIES EXPORT_NAME ${layer})
  install(DIRECTORY ${layer}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hinfdob/${layer} FILES_MATCHING PATTERN "*.h")
endforeach()
install(TARGETS hinfdob_lft hinfdob_lmi hinfdob_synth hinfdob_io EXPORT hinfdobTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} ${CMAKE_INSTALL_INCLUDEDIR}/hinfdob)
install(TARGETS hinfdob RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT hinfdobTargets NAMESPACE hinfdob:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hinfdob)
configure_package_config_file(cmake/hinfdobConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/hinfdobConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hinfdob)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/hinfdobConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/hinfdobConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/hinfdobConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hinfdob)

enable_testing()
option(HINFDOB_TESTS "Build the tests" ON)
if(HINFDOB_TESTS)
  add_subdirectory(tests)
endif()
