cmake_minimum_required(VERSION 3.22)
project(bbq VERSION 0.1 LANGUAGES CXX)

# bbq: ball-bumping quadruped. Layers (dependencies point downward only; scripts/check_layers.sh):
#   model <- plan, qp, estimate <- control <- io <- sim <- system <- apps
# model/ is pure math on Eigen; only sim/ includes mujoco.h; system/ is the configuration and the
# assembly (the episode's controller, the episode runner, case and result files).

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(BBQ_WERROR "Treat warnings as errors" OFF)
option(BBQ_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wno-sign-compare)
# GCC 12 reports false -Wrestrict positives inside std::string concatenation (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-restrict)
endif()
if(BBQ_WERROR)
  add_compile_options(-Werror)
endif()
if(BBQ_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  # After the build type's flags, so these win. -O1: the sanitizers' own advice for usable
  # speed (the sanitised ctest took 978 s at -O0 and 207 s at -O1 on 2 cores; the build 438 s
  # and 580 s). -g1: line tables only, the reports keep file:line. GCC 12 at -O1 with ASan
  # warns falsely of maybe-uninitialized members inside libstdc++ (std::regex's std::function
  # states), so that warning is off in this build only; Release keeps it.
  add_compile_options(-O1 -g1 -Wno-maybe-uninitialized)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)
find_package(mujoco REQUIRED)
# sim/camera_render: the ball found in the rendered camera image (ball.sensor: camera_render).
find_package(OpenCV REQUIRED COMPONENTS core imgproc)

# Each folder of src/bbq is one library; files are picked up by glob so a new .cc needs no edit here.
function(bbq_library name dir)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/bbq/${dir}/*.cc)
  if(srcs)
    add_library(${name} STATIC ${srcs})
    target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR}/src)
    target_link_libraries(${name} PUBLIC ${ARGN})
  else()  # header-only so far
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${CMAKE_SOURCE_DIR}/src)
    target_link_libraries(${name} INTERFACE ${ARGN})
  endif()
endfunction()

bbq_library(bbq_model model Eigen3::Eigen)
bbq_library(bbq_qp qp bbq_model)
bbq_library(bbq_plan plan bbq_model PkgConfig::IPOPT)
bbq_library(bbq_estimate estimate bbq_model)
bbq_library(bbq_control control bbq_model bbq_qp bbq_plan bbq_estimate)
bbq_library(bbq_io io bbq_control nlohmann_json::nlohmann_json)
target_compile_definitions(bbq_io PUBLIC BBQ_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
bbq_library(bbq_sim sim bbq_io bbq_control mujoco::mujoco)
target_include_directories(bbq_sim SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(bbq_sim PRIVATE ${OpenCV_LIBS})
bbq_library(bbq_system system bbq_sim bbq_io yaml-cpp)
set(BBQ_LIBS bbq_system bbq_sim bbq_io bbq_control bbq_plan bbq_qp bbq_estimate bbq_model
    Threads::Threads)

# `bbq --version`: the project version and the git commit at configure time ("unknown" outside
# a git checkout). A commit re-runs the configure (HEAD's reflog is a configure dependency);
# only main.cc sees the definitions, so only it is rebuilt.
set(BBQ_GIT_COMMIT unknown)
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short HEAD
                  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                  RESULT_VARIABLE git_rc OUTPUT_VARIABLE git_out ERROR_QUIET
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(git_rc EQUAL 0 AND git_out MATCHES "^[0-9a-f]+$")
    set(BBQ_GIT_COMMIT ${git_out})
    execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --absolute-git-dir
                    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                    RESULT_VARIABLE git_rc OUTPUT_VARIABLE git_dir ERROR_QUIET
                    OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(git_rc EQUAL 0 AND EXISTS "${git_dir}/logs/HEAD")
      set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${git_dir}/logs/HEAD")
    endif()
  endif()
endif()
set(BBQ_VERSION_DEFINITIONS BBQ_VERSION="${PROJECT_VERSION}" BBQ_GIT_COMMIT="${BBQ_GIT_COMMIT}")

# The command line: every verb in the library bbq_cli (tests/cli feeds it argument lists
# in-process), main.cc alone in the executable.
file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/apps/bbq/*.cc)
list(REMOVE_ITEM app_srcs ${CMAKE_SOURCE_DIR}/apps/bbq/main.cc)
add_library(bbq_cli STATIC ${app_srcs})
target_include_directories(bbq_cli PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(bbq_cli PUBLIC ${BBQ_LIBS} CLI11::CLI11 benchmark::benchmark)
add_executable(bbq ${CMAKE_SOURCE_DIR}/apps/bbq/main.cc)
set_source_files_properties(${CMAKE_SOURCE_DIR}/apps/bbq/main.cc PROPERTIES
                            COMPILE_DEFINITIONS "${BBQ_VERSION_DEFINITIONS}")
target_link_libraries(bbq PRIVATE bbq_cli)

# Tests: one executable per folder of tests/, labelled `unit` (pure math, controllers, I/O: no
# simulator), `sim` (MuJoCo: physics and closed-loop episodes) or `report` (`bbq report` of a
# small real evaluation, rendered in headless Chromium), so `ctest -L unit` or `ctest -LE sim`
# picks a suite.
enable_testing()
include(GoogleTest)
# Build time (CI builds everything twice on 2 cores): the tests share one precompiled header of
# the heavy headers they all parse, and in Release their own code is compiled at -O1 (the
# libraries they test keep -O3; the optimiser on test bodies cost more than half the build).
set(BBQ_TEST_PCH <gtest/gtest.h> <Eigen/Core> <Eigen/Geometry> <Eigen/Cholesky> <cmath>
    <string> <vector> <sstream> <fstream> <filesystem> <algorithm> <random>)
set(bbq_pch_target "")
# Label `slow` (`ctest -L slow`; `ctest -LE slow` is the quick suite), in place of unit or sim:
# the tests that took 10 s or more in the Release or the sanitised build of a fresh clone's CI
# run on 2 cores (the estimator's many-seed consistency checks, the command-line fuzzing,
# batches at scale, the logged estimated-ball episode). The report (label report) and the Slurm
# cluster (slurm, slow) are slow too.
set(BBQ_SLOW_estimate
    "BallEstimator.CrossingCovarianceConsistent*:BallEstimator.OutliersGatedMissesAndDropoutBurstTolerated")
set(BBQ_SLOW_cli "Fuzz.HostileCommandLines*")
set(BBQ_SLOW_sim "BatchAtScale.*:ClosedLoopEstimatedBall.LogsAnEstimateWithinItsSigmaAndPlotsIt")
foreach(area model estimate plan qp control io system sim cli report)
  file(GLOB test_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/${area}/*.cc)
  if(test_srcs)
    if(area MATCHES "^(sim|cli|report)$")
      # MuJoCo runs here: a MuJoCo warning fails the test (tests/mujoco_warnings.h).
      add_executable(test_${area} ${test_srcs} ${CMAKE_SOURCE_DIR}/tests/mujoco_warnings_main.cc)
      target_link_libraries(test_${area} PRIVATE ${BBQ_LIBS} GTest::gtest)
    else()
      add_executable(test_${area} ${test_srcs})
      target_link_libraries(test_${area} PRIVATE ${BBQ_LIBS} GTest::gtest_main)
    endif()
    if(area STREQUAL "cli")
      target_link_libraries(test_${area} PRIVATE bbq_cli)
    endif()
    target_compile_definitions(test_${area} PRIVATE BBQ_BIN_DIR="$<TARGET_FILE_DIR:bbq>")
    add_dependencies(test_${area} bbq)  # tests that start the binary
    if(bbq_pch_target)
      target_precompile_headers(test_${area} REUSE_FROM ${bbq_pch_target})
    else()
      target_precompile_headers(test_${area} PRIVATE ${BBQ_TEST_PCH})
      set(bbq_pch_target test_${area})
    endif()
    if(CMAKE_BUILD_TYPE STREQUAL "Release")
      target_compile_options(test_${area} PRIVATE -O1)
    endif()
    # COST: ctest -j starts the costlier tests first, so the long report and closed-loop
    # tests do not run alone at the end of a fresh clone's run (which has no timing history).
    if(area STREQUAL "sim" OR area STREQUAL "report")
      set(label ${area})
      set(cost 10)
    else()
      set(label unit)
      set(cost 1)
    endif()
    if(area STREQUAL "report")
      set(cost 100)
    endif()
    # The tests of BBQ_SLOW_<area> (gtest filter patterns) are labelled `slow` instead; each
    # test is discovered once, in one of the two lists. (One label each: gtest_discover_tests
    # passes its PROPERTIES on as a flat list, so a list of labels would not survive.)
    if(DEFINED BBQ_SLOW_${area})
      gtest_discover_tests(test_${area} DISCOVERY_TIMEOUT 60 TEST_FILTER "${BBQ_SLOW_${area}}"
                           PROPERTIES TIMEOUT 600 LABELS slow COST ${cost})
      gtest_discover_tests(test_${area} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${BBQ_SLOW_${area}}"
                           PROPERTIES TIMEOUT 600 LABELS ${label} COST ${cost})
    else()
      gtest_discover_tests(test_${area} DISCOVERY_TIMEOUT 60
                           PROPERTIES TIMEOUT 600 LABELS ${label} COST ${cost})
    endif()
  endif()
endforeach()

# The Slurm scale-out (scripts/slurm/): a real single-node Slurm brought up and removed by the
# test itself, an array of 4 shards and the merge against one unsharded batch
# (tests/slurm/slurm_array_test.sh; `ctest -L slurm`). It starts munged, slurmctld and slurmd,
# so it runs as root (CI) and is skipped otherwise. It uses the machine's CPUs (PROCESSORS)
# and runs in the Release build only: it tests the scripts and the scheduler; the sharding
# and the merge themselves are tested in both builds by the batch's unit tests.
if(NOT BBQ_SANITIZE)
  add_test(NAME slurm_array
           COMMAND bash ${CMAKE_SOURCE_DIR}/tests/slurm/slurm_array_test.sh $<TARGET_FILE:bbq>)
  set_tests_properties(slurm_array PROPERTIES LABELS "slurm;slow" SKIP_RETURN_CODE 77 TIMEOUT 600
                       PROCESSORS 2)
endif()

# The command-line test compares `bbq --version` with the configured version and commit.
set_source_files_properties(${CMAKE_SOURCE_DIR}/tests/system/test_cli.cc PROPERTIES
                            COMPILE_DEFINITIONS "${BBQ_VERSION_DEFINITIONS}")

# Micro-benchmarks (Google Benchmark); the headline figures come from `bbq bench ...`.
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.cc)
if(bench_srcs AND NOT BBQ_SANITIZE)  # timings of a sanitised build mean nothing
  add_executable(bbq_microbench ${bench_srcs})
  target_link_libraries(bbq_microbench PRIVATE ${BBQ_LIBS} benchmark::benchmark_main)
endif()
