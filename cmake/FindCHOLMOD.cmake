# FindCHOLMOD.cmake - SuiteSparse CHOLMOD, as imported target CHOLMOD::CHOLMOD.
#
# Debian 12's SuiteSparse 5.12 (libsuitesparse-dev) has no CMake config or pkg-config file:
# headers in /usr/include/suitesparse, libraries in the multiarch folder. SuiteSparse 7+
# ships a CMake config (target SuiteSparse::CHOLMOD), which is used when present.
#
# Result variables: CHOLMOD_FOUND, CHOLMOD_VERSION, CHOLMOD_INCLUDE_DIR, CHOLMOD_LIBRARIES.
# Hints: CHOLMOD_ROOT (CMake's <Package>_ROOT) or CMAKE_PREFIX_PATH.
#
# libcholmod.so records its own dependencies (AMD, COLAMD, CAMD, CCOLAMD, METIS, BLAS,
# LAPACK, libgomp), so a shared link needs only it; the SuiteSparse libraries it calls are
# required and linked as well, so a partial install fails here rather than at link time.

find_package(CHOLMOD CONFIG QUIET NAMES CHOLMOD)
if(TARGET SuiteSparse::CHOLMOD AND NOT TARGET CHOLMOD::CHOLMOD)
  add_library(CHOLMOD::CHOLMOD INTERFACE IMPORTED)
  set_target_properties(CHOLMOD::CHOLMOD PROPERTIES INTERFACE_LINK_LIBRARIES SuiteSparse::CHOLMOD)
  include(FindPackageHandleStandardArgs)
  find_package_handle_standard_args(CHOLMOD CONFIG_MODE)
  return()
endif()

find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
find_library(CHOLMOD_LIBRARY cholmod)
set(_cholmod_deps amd colamd camd ccolamd suitesparseconfig)
set(_cholmod_dep_vars)
foreach(_lib IN LISTS _cholmod_deps)
  string(TOUPPER ${_lib} _up)
  find_library(CHOLMOD_${_up}_LIBRARY ${_lib})
  mark_as_advanced(CHOLMOD_${_up}_LIBRARY)
  list(APPEND _cholmod_dep_vars CHOLMOD_${_up}_LIBRARY)
endforeach()

# The version: cholmod_core.h in SuiteSparse 5, cholmod.h in 7.
foreach(_h cholmod_core.h cholmod.h)
  if(CHOLMOD_INCLUDE_DIR AND NOT CHOLMOD_VERSION AND EXISTS "${CHOLMOD_INCLUDE_DIR}/${_h}")
    file(STRINGS "${CHOLMOD_INCLUDE_DIR}/${_h}" _v
         REGEX "^#define CHOLMOD_(MAIN|SUB|SUBSUB)_VERSION +[0-9]+")
    if(_v MATCHES "MAIN_VERSION +([0-9]+).*SUB_VERSION +([0-9]+).*SUBSUB_VERSION +([0-9]+)")
      set(CHOLMOD_VERSION "${CMAKE_MATCH_1}.${CMAKE_MATCH_2}.${CMAKE_MATCH_3}")
    endif()
  endif()
endforeach()

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(CHOLMOD
  REQUIRED_VARS CHOLMOD_LIBRARY CHOLMOD_INCLUDE_DIR ${_cholmod_dep_vars}
  VERSION_VAR CHOLMOD_VERSION)

if(CHOLMOD_FOUND)
  set(CHOLMOD_LIBRARIES ${CHOLMOD_LIBRARY})
  foreach(_var IN LISTS _cholmod_dep_vars)
    list(APPEND CHOLMOD_LIBRARIES ${${_var}})
  endforeach()
  if(NOT TARGET CHOLMOD::CHOLMOD)
    add_library(CHOLMOD::CHOLMOD UNKNOWN IMPORTED)
    list(SUBLIST CHOLMOD_LIBRARIES 1 -1 _cholmod_rest)
    set_target_properties(CHOLMOD::CHOLMOD PROPERTIES
      IMPORTED_LOCATION "${CHOLMOD_LIBRARY}"
      INTERFACE_INCLUDE_DIRECTORIES "${CHOLMOD_INCLUDE_DIR}"
      INTERFACE_LINK_LIBRARIES "${_cholmod_rest}")
  endif()
endif()
mark_as_advanced(CHOLMOD_INCLUDE_DIR CHOLMOD_LIBRARY)
unset(_cholmod_deps)
unset(_cholmod_dep_vars)
