/* demo_scene.h -- the built-in default scene: a garden chair (the paper's
 * Fig. 8) as cubic B-spline coefficients, 0 = empty, 100 = solid, with
 * smooth transitions over a few cells. */
#ifndef DEMO_SCENE_H
#define DEMO_SCENE_H

/* Fill P (n^3 values, C order) with the chair scaled to an n^3 mesh. */
void demo_chair(int n, double *P);

/* A smooth blob field for benchmarks of any mesh size (nu x nv x nw):
 * a few overlapping soft spheres, 0..100. */
void demo_blobs(int nu, int nv, int nw, double *P);

#endif
