cmake_minimum_required(VERSION 3.18)
project(uavarena CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2")

option(UAVARENA_WITH_TORCH "Build the LibTorch layers (players, league, analysis, cli)" ON)
# MPI scale-out (parallel/, docs/scaling.md): ON when an MPI implementation is found.
set(MPI_CXX_SKIP_MPICXX ON)  # the C API only; no C++ bindings
find_package(MPI QUIET COMPONENTS CXX)
option(UAVARENA_WITH_MPI "Build with MPI (mpirun -n P uavarena ...); off: one process" ${MPI_CXX_FOUND})
option(UAVARENA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(UAVARENA_FUZZ "Build the libFuzzer targets in fuzz/ (clang; LibTorch-free)" OFF)

# The Python module (python/, pybind11) is built for Debian's Python, where setup.sh installs
# pybind11-dev, NumPy and pytest; a python3 earlier on PATH (pyenv, a venv) would lack them.
if(NOT DEFINED PYTHON_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(PYTHON_EXECUTABLE /usr/bin/python3)
endif()
if(UAVARENA_WITH_TORCH AND NOT UAVARENA_SANITIZE AND NOT UAVARENA_FUZZ)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
include(CMakeDependentOption)
cmake_dependent_option(UAVARENA_PYTHON "Build the Python module into build/python (pybind11)" ON
                       "pybind11_FOUND" OFF)
if(UAVARENA_PYTHON)
  # The module is a shared library that links the static layers below.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
endif()

add_compile_options(-Wall -Wextra)
# Warnings in uavarena's own code as errors. Every target here is the project's own; the
# third-party headers (LibTorch, Eigen, GoogleTest, pybind11, ...) are system includes, whose
# warnings the compiler does not report. CI turns it on (.ci/run, through scripts/setup.sh).
option(UAVARENA_WERROR "Treat warnings in uavarena's own code as errors (-Werror)" OFF)
if(UAVARENA_WERROR)
  add_compile_options(-Werror)
endif()
if(UAVARENA_SANITIZE)
  # Any UBSan finding fails the run (by default UBSan prints and carries on).
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()
if(UAVARENA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "UAVARENA_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  # Every library is instrumented for coverage and checked by ASan + UBSan; the fuzz
  # executables add libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark QUIET)

# Each layer is one library built from every .cpp in its folder.
# Dependency direction: analysis -> league -> players -> arena -> core.
# core: config keys, the INI reader and writer, FileError, atomic files, text helpers.
file(GLOB CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/core/*.cpp)
add_library(uavarena_core STATIC ${CORE_SOURCES})
target_include_directories(uavarena_core PUBLIC ${CMAKE_SOURCE_DIR})
# The source commit, on every build, for the provenance that results and checkpoints record
# (cli/options.cpp, core/invocation.cpp).
add_custom_target(uavarena_source_commit
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/source_commit.h
          -P ${CMAKE_SOURCE_DIR}/cmake/source_commit.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/source_commit.h)
add_dependencies(uavarena_core uavarena_source_commit)
target_include_directories(uavarena_core PRIVATE ${CMAKE_BINARY_DIR})

file(GLOB ARENA_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/arena/*.cpp)
add_library(uavarena_arena STATIC ${ARENA_SOURCES})
target_include_directories(uavarena_arena PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(uavarena_arena PUBLIC uavarena_core Eigen3::Eigen Threads::Threads)

# Scale-out layer: the MPI C API behind a small interface (parallel/comm.h); without MPI the
# same interface with one process. MPI's headers and flags stay private to this library.
file(GLOB PARALLEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/parallel/*.cpp)
add_library(uavarena_parallel STATIC ${PARALLEL_SOURCES})
target_include_directories(uavarena_parallel PUBLIC ${CMAKE_SOURCE_DIR})
if(UAVARENA_WITH_MPI)
  if(NOT MPI_CXX_FOUND)
    message(FATAL_ERROR "UAVARENA_WITH_MPI is ON but no MPI was found (apt-get install libopenmpi-dev openmpi-bin)")
  endif()
  target_compile_definitions(uavarena_parallel PRIVATE UAVARENA_WITH_MPI OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
  target_link_libraries(uavarena_parallel PRIVATE MPI::MPI_CXX)
  message(STATUS "uavarena: MPI scale-out on (${MPI_CXX_LIBRARIES})")
else()
  message(STATUS "uavarena: MPI scale-out off (one process)")
endif()

enable_testing()
include(GoogleTest)

file(GLOB ARENA_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/arena/*.cpp
     ${CMAKE_SOURCE_DIR}/tests/core/*.cpp)
add_executable(arena_tests ${ARENA_TESTS})
target_link_libraries(arena_tests PRIVATE uavarena_arena GTest::gtest_main)
target_compile_definitions(arena_tests PRIVATE UAVARENA_TEST_DATA="${CMAKE_SOURCE_DIR}/tests/data")
gtest_discover_tests(arena_tests DISCOVERY_TIMEOUT 60)

# bench_LAYER: the Google Benchmark programs bench/LAYER_*.cpp, linked to LIBRARY.
function(uavarena_add_bench layer library)
  if(NOT benchmark_FOUND)
    return()
  endif()
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/${layer}_*.cpp)
  if(sources)
    add_executable(bench_${layer} ${sources})
    target_link_libraries(bench_${layer} PRIVATE ${library} benchmark::benchmark_main)
  endif()
endfunction()
uavarena_add_bench(arena uavarena_arena)

if(UAVARENA_FUZZ)
  # The LibTorch-free readers of the players and league layers (configs, sidecars,
  # manifests), built on their own so that the fuzz targets need no LibTorch.
  find_package(nlohmann_json 3 REQUIRED)
  find_package(Boost REQUIRED COMPONENTS program_options)
  # Only the arena sources they need (configs, layouts, action sets, ORCA), to keep the
  # instrumented build short.
  set(FORMAT_SOURCES core/atomic_file.cpp core/ini.cpp core/text.cpp
      arena/channel.cpp arena/kinematics.cpp arena/observation.cpp arena/orca.cpp
      arena/orca_neighbors.cpp arena/orca_scenario.cpp arena/scenario_config.cpp
      players/checkpoint_format.cpp players/train_config.cpp
      players/scripted.cpp players/planner.cpp players/steering.cpp players/route.cpp
      league/manifest.cpp league/league_config.cpp league/meta_solver.cpp)
  list(TRANSFORM FORMAT_SOURCES PREPEND ${CMAKE_SOURCE_DIR}/)
  add_library(uavarena_formats STATIC ${FORMAT_SOURCES})
  target_include_directories(uavarena_formats PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(uavarena_formats PUBLIC Eigen3::Eigen Threads::Threads
                        nlohmann_json::nlohmann_json)
  foreach(target config scn sidecar manifest)
    add_executable(fuzz_${target} ${CMAKE_SOURCE_DIR}/fuzz/fuzz_${target}.cpp)
    target_link_libraries(fuzz_${target} PRIVATE uavarena_formats Boost::program_options)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

if(UAVARENA_WITH_TORCH)
  find_package(Torch REQUIRED)
  find_package(NLopt REQUIRED)
  find_package(Boost REQUIRED COMPONENTS program_options)
  find_package(nlohmann_json 3 REQUIRED)

  file(GLOB PLAYERS_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/players/*.cpp)
  add_library(uavarena_players STATIC ${PLAYERS_SOURCES})
  target_link_libraries(uavarena_players PUBLIC uavarena_arena uavarena_parallel ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json)
  # LibTorch's headers are not ours to warn about.
  target_include_directories(uavarena_players SYSTEM PUBLIC ${TORCH_INCLUDE_DIRS})

  file(GLOB LEAGUE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/league/*.cpp)
  add_library(uavarena_league STATIC ${LEAGUE_SOURCES})
  target_link_libraries(uavarena_league PUBLIC uavarena_players uavarena_parallel)

  file(GLOB ANALYSIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/analysis/*.cpp)
  add_library(uavarena_analysis STATIC ${ANALYSIS_SOURCES})
  target_link_libraries(uavarena_analysis PUBLIC uavarena_league NLopt::nlopt)
  # The replay page's template (analysis/replay_page.html), compiled in as a string.
  set(REPLAY_PAGE_HEADER ${CMAKE_BINARY_DIR}/generated/replay_page_html.h)
  add_custom_command(OUTPUT ${REPLAY_PAGE_HEADER}
    COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_SOURCE_DIR}/analysis/replay_page.html
            -DOUT=${REPLAY_PAGE_HEADER} -DNAME=kReplayPageHtml
            -P ${CMAKE_SOURCE_DIR}/cmake/embed_text.cmake
    DEPENDS ${CMAKE_SOURCE_DIR}/analysis/replay_page.html ${CMAKE_SOURCE_DIR}/cmake/embed_text.cmake)
  target_sources(uavarena_analysis PRIVATE ${REPLAY_PAGE_HEADER})
  target_include_directories(uavarena_analysis PRIVATE ${CMAKE_BINARY_DIR}/generated)

  # The commands (cli/cmd_*.cpp) are a library, so that the Python module runs the same code
  # as the binary; main.cpp is the process around them (MPI session, exit codes).
  file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/cli/*.cpp)
  list(REMOVE_ITEM CLI_SOURCES ${CMAKE_SOURCE_DIR}/cli/main.cpp)
  add_library(uavarena_cli STATIC ${CLI_SOURCES})
  target_link_libraries(uavarena_cli PUBLIC uavarena_analysis Boost::program_options)
  add_executable(uavarena ${CMAKE_SOURCE_DIR}/cli/main.cpp)
  target_link_libraries(uavarena PRIVATE uavarena_cli)
  add_dependencies(uavarena_cli uavarena_source_commit)
  target_include_directories(uavarena_cli PRIVATE ${CMAKE_BINARY_DIR})

  foreach(layer players league analysis)
    file(GLOB LAYER_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/${layer}/*.cpp)
    if(LAYER_TESTS)
      add_executable(${layer}_tests ${LAYER_TESTS})
      # Boost.Program_options: tests/league/fuzz_regression_test.cpp replays fuzz/fuzz_config.cpp.
      target_link_libraries(${layer}_tests PRIVATE uavarena_analysis Boost::program_options
                            GTest::gtest_main)
      target_compile_definitions(${layer}_tests PRIVATE UAVARENA_TEST_DATA="${CMAKE_SOURCE_DIR}/tests/data")
      # One ctest entry per test case (ctest -R picks one), as for the arena. Each process
      # loads LibTorch (about 0.5 s), which the two cores absorb: about 40 s in all.
      gtest_discover_tests(${layer}_tests DISCOVERY_TIMEOUT 60)
    endif()
  endforeach()

  file(GLOB CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/cli/*.sh)
  foreach(t ${CLI_TESTS})
    get_filename_component(name ${t} NAME_WE)
    add_test(NAME cli_${name} COMMAND bash ${t} $<TARGET_FILE:uavarena> ${CMAKE_SOURCE_DIR})
  endforeach()
  # One regression test per committed model version (ctest -R ModelRegression): a 50-episode
  # evaluation that must print its stored JSON (tests/model_regression/check.sh).
  file(STRINGS ${CMAKE_SOURCE_DIR}/tests/data/model_regression/cases.txt REGRESSION_CASES
       REGEX "^[a-z]")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
               ${CMAKE_SOURCE_DIR}/tests/data/model_regression/cases.txt)
  foreach(line ${REGRESSION_CASES})
    string(REGEX MATCH "^[^ ]+" version "${line}")
    add_test(NAME ModelRegression.${version}
             COMMAND bash ${CMAKE_SOURCE_DIR}/tests/model_regression/check.sh
                     $<TARGET_FILE:uavarena> ${CMAKE_SOURCE_DIR} ${version})
  endforeach()
  # MPI tests (tests/mpi/*.sh, same calling convention): they exit 77 = skipped when the
  # binary was built without MPI; each runs up to 3 ranks, so ctest -j counts them as 2.
  file(GLOB MPI_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/mpi/*.sh)
  foreach(t ${MPI_TESTS})
    get_filename_component(name ${t} NAME_WE)
    add_test(NAME mpi_${name} COMMAND bash ${t} $<TARGET_FILE:uavarena> ${CMAKE_SOURCE_DIR})
    set_tests_properties(mpi_${name} PROPERTIES SKIP_RETURN_CODE 77 PROCESSORS 2 TIMEOUT 600)
  endforeach()

  if(UAVARENA_PYTHON)
    add_subdirectory(python)
  endif()

  uavarena_add_bench(players uavarena_players)
endif()
