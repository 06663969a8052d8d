# Unit tests: one executable per module, each against an independent reference (label
# unit). Analytic flow tests (label analytic) and integration tests that run the mpsflow
# binary (label integration) follow. Validation runs are labelled validation and are not
# part of the default suite (scripts/validate.sh).
set(MPS_UNIT_TESTS test_kernel test_operators test_neighbours test_config test_io test_ppe
                   test_forces test_stats test_transient test_amg test_means test_wake test_remap
                   test_multires test_layout)
foreach(t ${MPS_UNIT_TESTS} test_flows)
  add_executable(${t} ${t}.c)
  target_link_libraries(${t} PRIVATE mpsflow_core mpsflow_hdf5)
  target_compile_definitions(${t} PRIVATE _POSIX_C_SOURCE=200809L
                                          MPS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_test(NAME ${t} COMMAND ${t})
endforeach()
set_tests_properties(${MPS_UNIT_TESTS} PROPERTIES LABELS unit)
set_tests_properties(test_flows PROPERTIES LABELS analytic)

# Integration: the binary end to end (tests/cli_tests.sh NAME BINARY SOURCE_DIR).
foreach(t channel restart cfl_schedule threads remap signal bad_input blowup failures check resolution shedding steady regression
          write_fail full_disk lock memory exits)
  add_test(NAME cli_${t}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_tests.sh ${t} $<TARGET_FILE:mpsflow>
                   ${CMAKE_SOURCE_DIR})
  set_tests_properties(cli_${t} PROPERTIES LABELS integration)
endforeach()
# Long checks (label long, outside the default suite: ctest -L long), documented with their
# last results in docs/reliability.md.
add_test(NAME cli_memory_peaks
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_tests.sh memory_peaks $<TARGET_FILE:mpsflow>
                 ${CMAKE_SOURCE_DIR})
set_tests_properties(cli_memory_peaks PROPERTIES LABELS "integration;long" TIMEOUT 1800)
add_test(NAME cli_kill
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_tests.sh kill $<TARGET_FILE:mpsflow>
                 ${CMAKE_SOURCE_DIR})
set_tests_properties(cli_kill PROPERTIES LABELS "integration;long" TIMEOUT 3600)
# `mpsflow bench`: the report's structure and arithmetic on a tiny case, never its timings.
add_test(NAME cli_bench COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench_test.sh
                                $<TARGET_FILE:mpsflow> ${CMAKE_SOURCE_DIR})
set_tests_properties(cli_bench PROPERTIES LABELS integration)
# The resolution study's extrapolation (bench/speed_accuracy.py) against analytic data.
find_program(PYTHON3 python3 REQUIRED)
add_test(NAME bench_extrapolation
         COMMAND ${PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_extrapolation.py)
set_tests_properties(bench_extrapolation PROPERTIES LABELS unit)
# The chart's error column (bench/speed_accuracy.py) on the committed results against a hand
# computation from summary.json / result.json and results/openfoam/converged.json; Debian's
# python3 (numpy: the study's window means).
add_test(NAME bench_speed_accuracy_errors
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_speed_accuracy_errors.py)
set_tests_properties(bench_speed_accuracy_errors PROPERTIES LABELS unit)
# How far a drag series wanders (bench/wander.py) against an AR(1) series' exact block
# statistics; Debian's python3, where scripts/setup.sh installs numpy.
add_test(NAME bench_wander COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_wander.py)
set_tests_properties(bench_wander PROPERTIES LABELS unit)
# Observed order, Richardson extrapolate and GCI (bench/openfoam/gci.py) against hand-computed
# three-mesh examples with exact power-law data.
add_test(NAME test_gci COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_gci.py)
set_tests_properties(test_gci PROPERTIES LABELS unit)
# The post-processing module (pipelines/mpspost, pipelines/post.py) on synthetic run folders
# of an analytic wake and a known perimeter pressure, on missing, truncated and foreign
# files, and on a short coarse run against means.hdf and summary.json (tests/test_post.py);
# Debian's python3 with numpy and h5py.
foreach(t synthetic errors run)
  add_test(NAME post_${t}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_post.py ${t}
                   $<TARGET_FILE:mpsflow> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/post/${t})
  set_tests_properties(post_${t} PROPERTIES LABELS integration)
endforeach()
# The figure command (pipelines/figures.py) on the committed results and short coarse runs
# it makes, with those runs given as RUNs, and the extract command (pipelines/extract.py) on
# one of them: every line figure, the report, each figure's data against the post module or
# the committed file it came from, each image for plotted content (tests/test_figures.py);
# Debian's python3 with numpy, h5py and matplotlib.
add_test(NAME figures_short
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_figures.py short
                 $<TARGET_FILE:mpsflow> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/figures/short)
set_tests_properties(figures_short PROPERTIES LABELS integration TIMEOUT 900
                     FIXTURES_SETUP figures_runs)
add_test(NAME figures_extract
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_figures.py extract
                 $<TARGET_FILE:mpsflow> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/figures/extract)
set_tests_properties(figures_extract PROPERTIES LABELS integration FIXTURES_REQUIRED figures_runs)
add_test(NAME figures_errors
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_figures.py errors
                 $<TARGET_FILE:mpsflow> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/figures/errors)
set_tests_properties(figures_errors PROPERTIES LABELS integration)
# The field figures (pvbatch renders through pipelines/render.py) on the same short runs:
# label paraview, one Xvfb at a time; needs Debian's paraview and xvfb-run.
find_program(FIGURES_PVBATCH pvbatch)
find_program(FIGURES_XVFB_RUN xvfb-run)
if(FIGURES_PVBATCH AND FIGURES_XVFB_RUN)
  add_test(NAME figures_fields
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_figures.py fields
                   $<TARGET_FILE:mpsflow> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/figures/fields)
  set_tests_properties(figures_fields PROPERTIES LABELS "integration;paraview" TIMEOUT 600
                       RESOURCE_LOCK xvfb FIXTURES_REQUIRED figures_runs)
endif()

# ParaView opens a run's output (needs pvpython from Debian's paraview package).
find_program(PVPYTHON pvpython)
if(PVPYTHON)
  add_test(NAME pv_output
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_tests.sh paraview $<TARGET_FILE:mpsflow>
                   ${CMAKE_SOURCE_DIR} ${PVPYTHON})
  set_tests_properties(pv_output PROPERTIES LABELS "integration;paraview")
  add_test(NAME pv_means COMMAND bash -c "d=$(mktemp -d) && $<TARGET_FILE:test_means> $d >/dev/null && ${PVPYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/pv_check_means.py $d; r=$?; rm -rf $d; exit $r")
  set_tests_properties(pv_means PROPERTIES LABELS "integration;paraview")
endif()

# The ParaView state files (pipelines/state_*.py) and pipelines/render.py on a short coarse
# run: pvbatch renders each state and its data are checked against the run's files; the GUI
# loads each under Xvfb (tests/pv_state_tests.sh). Needs Debian's paraview (pvbatch, the GUI)
# and xvfb-run; `pv_state_run` makes the run the others read.
find_program(PVBATCH pvbatch)
find_program(PARAVIEW_GUI paraview)
find_program(XVFB_RUN xvfb-run)
if(PVBATCH AND PARAVIEW_GUI AND XVFB_RUN)
  set(MPS_PV_WORK ${CMAKE_CURRENT_BINARY_DIR}/pvstate)
  foreach(t run states gui render)
    add_test(NAME pv_state_${t}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pv_state_tests.sh ${t}
                     $<TARGET_FILE:mpsflow> ${CMAKE_SOURCE_DIR} ${MPS_PV_WORK})
    set_tests_properties(pv_state_${t} PROPERTIES LABELS "integration;paraview" TIMEOUT 300
                         RESOURCE_LOCK xvfb)
  endforeach()
  set_tests_properties(pv_state_run PROPERTIES FIXTURES_SETUP pv_state_run)
  set_tests_properties(pv_state_states pv_state_gui pv_state_render
                       PROPERTIES FIXTURES_REQUIRED pv_state_run)
endif()

# In situ (label catalyst): real ParaView Catalyst pipelines run by the binary, their
# extracts checked independently (tests/catalyst_check.py); PNG rendering under xvfb-run.
# `catalyst_channel` compares its images with those of `catalyst_wake` (a fixture).
if(MPSFLOW_CATALYST)
  find_program(XVFB_RUN xvfb-run REQUIRED)
  set(MPS_CATALYST_WORK ${CMAKE_CURRENT_BINARY_DIR}/catalyst)
  foreach(t wake channel errors live)
    add_test(NAME catalyst_${t}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/catalyst_tests.sh ${t}
                     $<TARGET_FILE:mpsflow> ${CMAKE_SOURCE_DIR} ${MPS_CATALYST_WORK})
    set_tests_properties(catalyst_${t} PROPERTIES LABELS "integration;catalyst" TIMEOUT 300
                         RESOURCE_LOCK xvfb)
  endforeach()
  set_tests_properties(catalyst_wake PROPERTIES FIXTURES_SETUP catalyst_wake_run)
  set_tests_properties(catalyst_channel PROPERTIES FIXTURES_REQUIRED catalyst_wake_run)
else()
  # Without the adaptor, asking for a pipeline is a clear input error.
  add_test(NAME cli_no_catalyst
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_tests.sh no_catalyst
                   $<TARGET_FILE:mpsflow> ${CMAKE_SOURCE_DIR})
  set_tests_properties(cli_no_catalyst PROPERTIES LABELS integration)
endif()

# Fuzzing (tests/fuzz): libFuzzer targets for the case file with overrides, the checkpoint
# reader and the CSV readers of `mpsflow summarize`, built with clang as a project of their
# own (they need clang's -fsanitize=fuzzer; the solver may be built with gcc). A short run
# of each (seconds, label fuzz) is in the default suite; the long one (1e6 executions a
# target, labels fuzz and long) is not: ctest -L long. MPSFLOW_FUZZ (top CMakeLists.txt).
if(MPSFLOW_FUZZ)
  if(NOT MPSFLOW_CLANG)
    message(FATAL_ERROR "MPSFLOW_FUZZ needs clang (scripts/setup.sh installs it)")
  endif()
  include(ExternalProject)
  set(MPS_FUZZ_TARGETS case checkpoint forces centreline surface)
  set(_fuzz_bins)
  foreach(t ${MPS_FUZZ_TARGETS})
    list(APPEND _fuzz_bins ${CMAKE_CURRENT_BINARY_DIR}/fuzz/fuzz_${t})
  endforeach()
  ExternalProject_Add(mpsflow_fuzz
    SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/fuzz
    BINARY_DIR ${CMAKE_CURRENT_BINARY_DIR}/fuzz
    CMAKE_ARGS -DCMAKE_C_COMPILER=${MPSFLOW_CLANG} -DCMAKE_BUILD_TYPE=RelWithDebInfo
               -DMPSFLOW_SOURCE_DIR=${CMAKE_SOURCE_DIR}
    BUILD_ALWAYS ON
    INSTALL_COMMAND ""
    BUILD_BYPRODUCTS ${_fuzz_bins})
  foreach(t ${MPS_FUZZ_TARGETS})
    add_test(NAME fuzz_${t}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run.sh
                     ${CMAKE_CURRENT_BINARY_DIR}/fuzz/fuzz_${t} ${CMAKE_SOURCE_DIR} ${t} short 5)
    set_tests_properties(fuzz_${t} PROPERTIES LABELS fuzz TIMEOUT 120)
    add_test(NAME fuzz_${t}_long
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run.sh
                     ${CMAKE_CURRENT_BINARY_DIR}/fuzz/fuzz_${t} ${CMAKE_SOURCE_DIR} ${t} long 1000000)
    set_tests_properties(fuzz_${t}_long PROPERTIES LABELS "fuzz;long" TIMEOUT 3600
                         RESOURCE_LOCK fuzz_long)
  endforeach()
endif()

# The outputs of two coarse reference runs (Re = 200 past the kick, Re = 40 past the ramp)
# against their sha256 at the reference commit: a change of the code's shape must leave
# every bit of the results as it was (tests/reference/runs.sh).
add_test(NAME reference_runs
         COMMAND bash -c "bash ${CMAKE_CURRENT_SOURCE_DIR}/reference/runs.sh $<TARGET_FILE:mpsflow> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/reference | diff ${CMAKE_CURRENT_SOURCE_DIR}/reference/hashes.sha256 -")
set_tests_properties(reference_runs PROPERTIES LABELS integration TIMEOUT 1200)

# The layering: the neighbour-list primitives only inside the pair loop's module
# (physics/neighbours.[ch]), and no include against the layer order
# (main -> run/bench/remap -> analysis -> io -> physics -> case -> base).
add_test(NAME check_layers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(check_layers PROPERTIES LABELS unit)
# Code, scripts and docs say what the code is, not how it came about: no issue numbers,
# names of stretches of work or citations of a note outside the repository
# (tests/check_words.sh keeps the word list; the two records are exempt).
add_test(NAME check_words COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_words.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(check_words PROPERTIES LABELS unit)
# The two records are references by subject: no heading of docs/validation.md or
# docs/benchmarks.md names a stretch of work or a date, and validation.md's top-level sections
# are its seven subjects in order (tests/check_headings.sh keeps the word list and the list).
add_test(NAME check_headings COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_headings.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(check_headings PROPERTIES LABELS unit)
