/* io.h - output files: VTKHDF particle snapshots, the .hdf.series time index, atomic files.
 *
 * Every final file is written under a temporary name in the same folder and renamed into
 * place, so a crash never leaves a truncated file under a final name. Only io_hdf5.c
 * includes hdf5.h. */
#ifndef MPS_IO_H
#define MPS_IO_H

#include <stddef.h>
#include "particles.h"
#include "status.h"

/* Write the non-ghost particles (F, W1, WD) of p as one VTKHDF 1.0 UnstructuredGrid file of
 * vertex cells that ParaView 5.11 opens (VTKHDFReader, extension .hdf).
 * Points: (x, y, 0) in m. Point data: velocity (3 components, m/s, w = 0), pressure (Pa),
 * number_density (dimensionless), type (enum mps_type), id (permanent id), outlet_band (0/1).
 * Field data: TimeValue (s), Step. Written to path + ".tmp", then renamed to path. */
enum mps_status io_write_snapshot(const char *path, const struct particles *p, double time_s,
				  long step) MPS_MUST_CHECK;

/* Write a ParaView file series index, {"file-series-version": "1.0", "files": [...]}, with
 * names relative to the series file's folder; atomically. */
enum mps_status io_write_series(const char *path, const char *const *names, const double *times,
				size_t n) MPS_MUST_CHECK;

/* Write text to path atomically (temporary name, fsync, rename). */
enum mps_status io_write_text_atomic(const char *path, const char *text, size_t len) MPS_MUST_CHECK;

/* Rename tmp onto final after fsync of tmp; reports errors on stderr naming both paths. */
enum mps_status io_commit_file(const char *tmp, const char *final_path) MPS_MUST_CHECK;

#endif
