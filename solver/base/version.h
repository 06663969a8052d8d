/* version.h - the commit the binary was built from (`git describe --always --dirty`, taken
 * at build time by cmake/version.cmake, "unknown" outside a git checkout). */
#ifndef MPS_VERSION_H
#define MPS_VERSION_H

extern const char mpsflow_commit[];

#endif
