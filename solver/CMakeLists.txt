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

add_library(mpsflow_core STATIC
  config.c
  particles.c
  neighbours.c
  operators.c
  boundary.c
  ppe.c
  amg.c
  sim.c
  forces.c
  checkpoint.c
  diagnostics.c
  io_hdf5.c
  means.c
  remap.c
  io_series.c
  summary.c
  bench.c
  run.c
  stats.c
  summarize.c
  wake.c
  ${CMAKE_BINARY_DIR}/version.c
)
add_dependencies(mpsflow_core mpsflow_version)
target_include_directories(mpsflow_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(mpsflow_core PRIVATE
  MPSFLOW_BUILD_TYPE="${CMAKE_BUILD_TYPE}" _POSIX_C_SOURCE=200809L)
target_link_libraries(mpsflow_core PUBLIC PkgConfig::INIH PkgConfig::FFTW3 CHOLMOD::CHOLMOD
                      OpenMP::OpenMP_C m
                      PRIVATE mpsflow_hdf5)

add_executable(mpsflow main.c)
target_compile_definitions(mpsflow PRIVATE _POSIX_C_SOURCE=200809L
  MPSFLOW_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
target_link_libraries(mpsflow PRIVATE mpsflow_core)
