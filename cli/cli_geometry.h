/* cli_geometry.h -- what a user needs to see of a fitted volume's
 * geometry: samples, spacing, world bounds and axis orientation. */
#ifndef CLI_GEOMETRY_H
#define CLI_GEOMETRY_H

#include "splinecast.h"

/* The voxel axes' directions as world axis codes, as nibabel's
 * aff2axcodes names them (x+ R, x- L, y+ A, y- P, z+ S, z- I), from the
 * 3x3 part of a voxel-to-world affine (row-major [M | t]): codes[3] and a
 * NUL.  Each voxel axis takes the world axis its column is closest to,
 * each world axis once. */
void cli_axcodes(const double affine[12], char codes[4]);
/* The largest angle (degrees) between a voxel axis and its world axis. */
double cli_obliquity_deg(const double affine[12]);

/* Print the geometry of a volume whose samples (dims[3]) sit at voxel
 * indices mapped by affine: dims, spacing, world bounds of the sample box,
 * orientation codes and whether the axes are oblique. */
void cli_print_geometry(const char *indent, const int64_t dims[3], const double affine[12]);

#endif
