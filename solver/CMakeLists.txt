# One static library per layer; each links only the layers below it, so a call that runs
# against the order (main -> run -> analysis -> io -> physics -> case -> base) fails to link,
# and tests/check_layers.sh fails on an include that does.
#   base      status, the reporting context, the clock, the commit stamp
#   case      the case file: keys, parser, checks, resolved-case writer
#   physics   what a time step does to particles; knows nothing of files
#   io        one writer or reader per format (snapshots, checkpoint, CSV series, summary)
#   analysis  force statistics, in-run means, wake quantities
#   mpsflow_core (run.c, check.c, bench.c, remap.c, memory.c) the run loop, the check report
#             and the memory guard above them; main.c the command line

# HDF5 for io_hdf5.c and for tests that read its files back. The OpenMPI build's hdf5.h
# includes mpi.h, whose folder FindHDF5 leaves out of HDF5_INCLUDE_DIRS; libhdf5 itself
# links libmpi, and no MPI call is made (serial files, no MPI_Init).
add_library(mpsflow_hdf5 INTERFACE)
target_include_directories(mpsflow_hdf5 SYSTEM INTERFACE ${HDF5_INCLUDE_DIRS})
target_link_libraries(mpsflow_hdf5 INTERFACE ${HDF5_C_LIBRARIES})
if(HDF5_IS_PARALLEL)
  find_package(MPI REQUIRED COMPONENTS C)
  target_include_directories(mpsflow_hdf5 SYSTEM INTERFACE ${MPI_C_INCLUDE_DIRS})
endif()

set(MPS_DEFS _POSIX_C_SOURCE=200809L)

add_library(mpsflow_base STATIC base/report.c ${CMAKE_BINARY_DIR}/version.c)
add_dependencies(mpsflow_base mpsflow_version)
target_include_directories(mpsflow_base PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(mpsflow_base PRIVATE ${MPS_DEFS})

add_library(mpsflow_case STATIC
  case/keys.c
  case/values.c
  case/config.c
  case/finish.c
  case/pipelines.c
  case/config_write.c
  case/real_text.c
)
target_compile_definitions(mpsflow_case PRIVATE ${MPS_DEFS})
target_link_libraries(mpsflow_case PUBLIC mpsflow_base PkgConfig::INIH m)

add_library(mpsflow_physics STATIC
  physics/particles.c
  physics/neighbours.c
  physics/operators.c
  physics/multires.c
  physics/refine.c
  physics/boundary.c
  physics/ppe.c
  physics/projection.c
  physics/amg.c
  physics/lattice.c
  physics/domain.c
  physics/debug.c
  physics/sim.c
  physics/sim_sizes.c
  physics/forces.c
)
target_compile_definitions(mpsflow_physics PRIVATE ${MPS_DEFS})
target_link_libraries(mpsflow_physics PUBLIC mpsflow_case CHOLMOD::CHOLMOD OpenMP::OpenMP_C m)

add_library(mpsflow_io STATIC
  io/io_hdf5.c
  io/io_series.c
  io/checkpoint.c
  io/diagnostics.c
  io/summary.c
  io/output.c
  io/lock.c
)
target_compile_definitions(mpsflow_io PRIVATE ${MPS_DEFS})
target_link_libraries(mpsflow_io PUBLIC mpsflow_physics PRIVATE mpsflow_hdf5)

add_library(mpsflow_analysis STATIC
  analysis/series.c
  analysis/filter.c
  analysis/window.c
  analysis/crossings.c
  analysis/spectrum.c
  analysis/transient.c
  analysis/averaging.c
  analysis/summarize.c
  analysis/wake.c
  analysis/means.c
)
target_compile_definitions(mpsflow_analysis PRIVATE ${MPS_DEFS})
target_link_libraries(mpsflow_analysis PUBLIC mpsflow_io PkgConfig::FFTW3 OpenMP::OpenMP_C)

add_library(mpsflow_core STATIC
  remap.c
  bench.c
  run.c
  check.c
  memory.c
)
target_compile_definitions(mpsflow_core PRIVATE
  MPSFLOW_BUILD_TYPE="${CMAKE_BUILD_TYPE}" ${MPS_DEFS})
target_link_libraries(mpsflow_core PUBLIC mpsflow_analysis OpenMP::OpenMP_C m)

add_executable(mpsflow main.c)
target_compile_definitions(mpsflow PRIVATE ${MPS_DEFS} MPSFLOW_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
target_link_libraries(mpsflow PRIVATE mpsflow_core)
