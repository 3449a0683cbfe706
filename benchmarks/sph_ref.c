/* One SPH step in plain C, the yardstick of benchmarks/throughput.py --compare-c.
 *
 * The work is sphsim's core on the benchmark case: N particles uniformly at random in the unit
 * box (1D, 2D or 3D), M4 cubic spline with fixed h chosen so that NGB neighbours fall within the
 * support 2h on average, mass 1/N, summation density, then the symmetric pressure force
 *   a_i = -sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2) grad W(r_ij, h),  P = 0.1 rho^2.
 * Every step re-bins the particles into cells of the support size (a counting sort, particles
 * stored in cell order), so that the cells of one row along x are one contiguous index range;
 * both passes are gather loops over particles (OpenMP), and the inner loop over a row is
 * branch-free so that the compiler vectorises it.
 *
 * build: cc -O3 -march=native -ffast-math -fopenmp benchmarks/sph_ref.c -o sph_ref -lm
 * run:   OMP_NUM_THREADS=T ./sph_ref DIM N NGB STEPS
 * prints one line: ref dim= n= ngb= threads= per_step=Xs dens=X force=X Mupd/s=X (after one
 * untimed warm-up step, as throughput.py times sphsim)
 */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>

typedef struct {
  int dim, cells_per_axis;
  long n, n_cells;
  double *x[3], *tmp[3];   /* positions, one array per axis; tmp: the re-ordering buffer */
  long *cell, *start;      /* cell of each particle; first particle of each cell (n_cells + 1) */
} Box;

static double cubic_w(double q) {          /* f(q) of the M4 spline, 0 beyond q = 2 */
  double a = fmax(2.0 - q, 0.0), b = fmax(1.0 - q, 0.0);
  return 0.25 * a * a * a - b * b * b;
}

static double cubic_dw_over_q(double q) {  /* f'(q) / q, finite at q = 0 */
  double a = fmax(2.0 - q, 0.0), b = fmax(1.0 - q, 0.0);
  return (-0.75 * a * a + 3.0 * b * b) / fmax(q, 1e-12);
}

static long cell_index(const Box *b, long i) {
  long c = 0;
  for (int k = b->dim - 1; k >= 0; k--) {
    long ck = (long)(b->x[k][i] * b->cells_per_axis);
    ck = ck < 0 ? 0 : ck >= b->cells_per_axis ? b->cells_per_axis - 1 : ck;
    c = c * b->cells_per_axis + ck;
  }
  return c;
}

static void sort_into_cells(Box *b) {
  for (long c = 0; c <= b->n_cells; c++) b->start[c] = 0;
  for (long i = 0; i < b->n; i++) { b->cell[i] = cell_index(b, i); b->start[b->cell[i] + 1]++; }
  for (long c = 0; c < b->n_cells; c++) b->start[c + 1] += b->start[c];
  long *next = malloc(sizeof(long) * b->n_cells);
  for (long c = 0; c < b->n_cells; c++) next[c] = b->start[c];
  for (long i = 0; i < b->n; i++) {
    long to = next[b->cell[i]]++;
    for (int k = 0; k < 3; k++) b->tmp[k][to] = b->x[k][i];
  }
  free(next);
  for (int k = 0; k < 3; k++) { double *t = b->x[k]; b->x[k] = b->tmp[k]; b->tmp[k] = t; }
  for (long i = 0; i < b->n; i++) b->cell[i] = cell_index(b, i);
}

/* The index ranges [lo, hi) of the rows of cells around cell c: 1, 3 or 9 of them. */
static int neighbour_rows(const Box *b, long c, long lo[9], long hi[9]) {
  int nc = b->cells_per_axis, rows = 0;
  int cx = c % nc, cy = b->dim > 1 ? (c / nc) % nc : 0, cz = b->dim > 2 ? c / ((long)nc * nc) : 0;
  int x0 = cx > 0 ? cx - 1 : 0, x1 = cx < nc - 1 ? cx + 1 : nc - 1;
  for (int z = cz - (b->dim > 2); z <= cz + (b->dim > 2); z++)
    for (int y = cy - (b->dim > 1); y <= cy + (b->dim > 1); y++) {
      if (y < 0 || y >= nc || z < 0 || z >= nc) continue;
      long row = ((long)z * nc + y) * nc;
      lo[rows] = b->start[row + x0];
      hi[rows++] = b->start[row + x1 + 1];
    }
  return rows;
}

int main(int argc, char **argv) {
  if (argc != 5) { fprintf(stderr, "usage: %s DIM N NGB STEPS\n", argv[0]); return 2; }
  Box b = {.dim = atoi(argv[1]), .n = atol(argv[2])};
  double ngb = atof(argv[3]);
  int steps = atoi(argv[4]);
  if (b.dim < 1 || b.dim > 3 || b.n < 1 || steps < 1) { fprintf(stderr, "bad arguments\n"); return 2; }
  double unit_ball = b.dim == 1 ? 2.0 : b.dim == 2 ? M_PI : 4.0 * M_PI / 3.0;
  double support = pow(ngb / (b.n * unit_ball), 1.0 / b.dim), h = 0.5 * support, m = 1.0 / b.n;
  double sigma = (b.dim == 1 ? 2.0 / 3.0 : b.dim == 2 ? 10.0 / (7.0 * M_PI) : 1.0 / M_PI) / pow(h, b.dim);
  double hinv = 1.0 / h, gnorm = sigma * hinv * hinv;
  b.cells_per_axis = (int)fmax(1.0, floor(1.0 / support));
  b.n_cells = 1;
  for (int k = 0; k < b.dim; k++) b.n_cells *= b.cells_per_axis;
  srand48(12345);
  for (int k = 0; k < 3; k++) {
    b.x[k] = malloc(sizeof(double) * b.n);
    b.tmp[k] = malloc(sizeof(double) * b.n);
    for (long i = 0; i < b.n; i++) b.x[k][i] = k < b.dim ? drand48() : 0.0;
  }
  b.cell = malloc(sizeof(long) * b.n);
  b.start = malloc(sizeof(long) * (b.n_cells + 1));
  double *rho = malloc(sizeof(double) * b.n), *p_rho2 = malloc(sizeof(double) * b.n), *acc[3];
  for (int k = 0; k < 3; k++) acc[k] = malloc(sizeof(double) * b.n);

  double t_dens = 0.0, t_force = 0.0, begin = omp_get_wtime();
  long neighbours = 0;
  for (int s = -1; s < steps; s++) {   /* step -1 warms up (thread pool, page faults), untimed */
    if (s == 0) { t_dens = t_force = 0.0; neighbours = 0; begin = omp_get_wtime(); }
    sort_into_cells(&b);
    const double *x = b.x[0], *y = b.x[1], *z = b.x[2];
    double t0 = omp_get_wtime();
#pragma omp parallel for schedule(static) reduction(+ : neighbours)
    for (long i = 0; i < b.n; i++) {
      long lo[9], hi[9];
      int rows = neighbour_rows(&b, b.cell[i], lo, hi);
      double sum = 0.0;
      long count = 0;
      for (int r = 0; r < rows; r++)
#pragma omp simd reduction(+ : sum, count)
        for (long j = lo[r]; j < hi[r]; j++) {
          double dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j];
          double q = sqrt(dx * dx + dy * dy + dz * dz) * hinv;
          sum += cubic_w(q);
          count += q < 2.0;
        }
      rho[i] = m * sigma * sum;
      p_rho2[i] = 0.1;   /* P / rho^2 with P = 0.1 rho^2 */
      neighbours += count - 1;
    }
    double t1 = omp_get_wtime();
#pragma omp parallel for schedule(static)
    for (long i = 0; i < b.n; i++) {
      long lo[9], hi[9];
      int rows = neighbour_rows(&b, b.cell[i], lo, hi);
      double ax = 0.0, ay = 0.0, az = 0.0;
      for (int r = 0; r < rows; r++)
#pragma omp simd reduction(+ : ax, ay, az)
        for (long j = lo[r]; j < hi[r]; j++) {
          double dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j];
          double q = sqrt(dx * dx + dy * dy + dz * dz) * hinv;
          double f = -m * (p_rho2[i] + p_rho2[j]) * gnorm * cubic_dw_over_q(q);
          ax += f * dx;
          ay += f * dy;
          az += f * dz;
        }
      acc[0][i] = ax;
      acc[1][i] = ay;
      acc[2][i] = az;
    }
    t_dens += t1 - t0;
    t_force += omp_get_wtime() - t1;
  }
  double total = omp_get_wtime() - begin, check = 0.0;
  for (long i = 0; i < b.n; i++) check += rho[i] + acc[0][i];   /* keeps the work observable */
  printf("ref dim=%d n=%ld ngb=%.1f threads=%d per_step=%.5fs dens=%.5f force=%.5f Mupd/s=%.3f check=%.6g\n",
         b.dim, b.n, (double)neighbours / ((double)b.n * steps), omp_get_max_threads(), total / steps,
         t_dens / steps, t_force / steps, b.n * steps / total / 1e6, check);
  return 0;
}
