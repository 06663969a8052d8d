# The in-situ interface (catalyst.h). With MPSFLOW_CATALYST=ON: one C++ file over Debian's
# ParaView 5.11 legacy Catalyst; without it, catalyst_stub.c, which refuses any pipeline, so
# the run loop has no build switch.
if(NOT MPSFLOW_CATALYST)
  add_library(mpsflow_catalyst STATIC catalyst_stub.c)
  target_include_directories(mpsflow_catalyst PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(mpsflow_catalyst PUBLIC mpsflow_physics)
  return()
endif()

# ParaView's CMake config names link targets of VTK's
# third-party modules that it does not itself find (Freetype, X11, GLEW, LibXml2, Boost,
# NetCDF, HDF5 HL); finding them first lets it generate (../shared/design/platform.md).
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/paraview-5.11/vtk)
find_package(Freetype REQUIRED)
find_package(X11 REQUIRED)
find_package(GLEW REQUIRED)
find_package(LibXml2 REQUIRED)
find_package(Boost REQUIRED)
find_package(NetCDF REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C HL)
if(NOT TARGET hdf5::hdf5_hl)
  add_library(hdf5::hdf5_hl INTERFACE IMPORTED)
  set_target_properties(hdf5::hdf5_hl PROPERTIES INTERFACE_LINK_LIBRARIES "${HDF5_HL_LIBRARIES}")
endif()
find_package(ParaView 5.11 REQUIRED COMPONENTS Catalyst PythonCatalyst)

add_library(mpsflow_catalyst STATIC catalyst.cxx)
target_include_directories(mpsflow_catalyst PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# VTK's headers do not pass -Wshadow and friends; the project's C warnings stay on solver/.
target_compile_options(mpsflow_catalyst PRIVATE -Wno-shadow -Wno-pedantic
                       -Wno-double-promotion)
target_link_libraries(mpsflow_catalyst PRIVATE ParaView::Catalyst ParaView::PythonCatalyst
                      VTK::CommonCore VTK::CommonDataModel)
target_include_directories(mpsflow_catalyst PRIVATE ${PROJECT_SOURCE_DIR}/solver)
