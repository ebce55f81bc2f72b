/*
 * rom_linalg.h - dense linear algebra for the host-side training of the
 * reduced-order model (POD-Galerkin with ECSW hyper-reduction), prefix rl_.
 *
 * Host-only C11, always double precision (not real_t), no global state, no
 * heap: every buffer belongs to the caller.  Every iterative loop has an
 * explicit cap and the function reports, by its return value, when the cap
 * was reached.  Written from the algorithms' descriptions (Golub & Van Loan,
 * Matrix Computations, 4th ed.: 5.1 Householder and Givens, 5.2.8 modified
 * Gram-Schmidt, 3.4 LU with partial pivoting, 8.3 the symmetric QR
 * algorithm; Lawson & Hanson, Solving Least Squares Problems, 1974, ch. 23
 * for NNLS).
 *
 * Measured (CPU time of one call, CLOCK_PROCESS_CPUTIME_ID) with a
 * throwaway timing program linked with rom_linalg.c, gcc 12.2 -O2 -g, on
 * the 2-core AMD EPYC development machine shared with other jobs (load
 * average 5-6 during the runs: upper bounds); A with entries uniform in
 * [-1, 1] (symmetrised for the eigenproblem):
 *   rl_sym_eig  n = 1000:  1.16 s and 1.42 s (two runs)
 *   rl_sym_eig  n = 2000:  12.1 s (the n^2 working set leaves the cache:
 *               the unblocked Householder phases stream A once per step)
 *   rl_nnls     m = 3000, n = 400, b = A x* + 0.1 uniform noise, x* with
 *               every other entry 0, rel_tol = 0, kkt_tol = 1e-10
 *               max_j |(A^T b)_j|: 0.41 s and 0.37 s, 306 positive entries
 * (before the vectorisable kernels and the batched QL rotations: 1.61 s,
 * 19.5 s, 0.58 s on a less loaded machine).
 */
#ifndef RL_ROM_LINALG_H
#define RL_ROM_LINALG_H

/* Iteration cap of rl_sym_eig: QL iterations per eigenvalue. */
#define RL_EIG_MAX_ITER 60

/* Workspace of rl_nnls in doubles and ints.  rl_nnls uses m n + 3 m + 2 n
 * doubles of it (the transformed copies of A and b, the residual, a
 * Householder vector, w, the passive-set solution) and 2 n ints (the column order P | Z and a
 * membership flag); the macros are the documented, larger contract. */
#define RL_NNLS_WORK(m, n) (((m) + 2) * ((n) + 2) + 3 * (m) + 3 * (n))
#define RL_NNLS_IWORK(n) (2 * (n))

/* Symmetric eigen-decomposition of the n x n matrix A (row-major, all n^2
 * entries read and assumed symmetric, destroyed on return):
 * Householder tridiagonalisation then implicit symmetric QL with Wilkinson
 * shifts.  On return w[0..n) holds the eigenvalues in DESCENDING order and
 * V (row-major n x n) the matching orthonormal eigenvectors as COLUMNS
 * (V[i*n + k] = component i of eigenvector k).  V must not alias A.
 * work: at least 2 n doubles.  Returns 0, -1 when an eigenvalue does not
 * converge in RL_EIG_MAX_ITER QL iterations (w and V are then not valid),
 * -2 for bad arguments (n < 1, a NULL pointer, V == A). */
int rl_sym_eig(int n, double *A, double *w, double *V, double *work);

/* Non-negative least squares (Lawson-Hanson active set):
 * min ||A x - b||_2 subject to x >= 0.  A is m x n COLUMN-major
 * (A[j*m + i]), b has length m; neither is modified.  x (length n) is
 * output only.  Stops when the KKT conditions hold (max over the zero set
 * of w_j <= kkt_tol, w = A^T (b - A x)), or, if rel_tol > 0, as soon as
 * ||A x - b|| <= rel_tol ||b|| (checked before every outer iteration: the
 * ECSW stopping rule of Farhat et al.), or when no column can be added
 * (every candidate is numerically dependent on the passive set, or the
 * passive set has m columns).  The least squares problem on the passive
 * set is solved by Householder QR, updated as columns enter (one
 * Householder reflection) and leave (Givens rotations), never by the
 * normal equations.  kkt_tol should be a small multiple of the rounding
 * level of w, e.g. 1e-10 * ||A^T b||_inf; 0 works but may spend outer
 * iterations on round-off.
 * work: RL_NNLS_WORK(m, n) doubles; iwork: RL_NNLS_IWORK(n) ints.
 * Returns the number of positive entries of x (>= 0), -1 if max_outer
 * outer iterations did not meet a stopping rule (or, not seen in the
 * tests, an inner loop exceeded its cap of n + 1 passes; x is then the
 * last feasible iterate), -2 for bad arguments. */
int rl_nnls(int m, int n, const double *A, const double *b, double *x,
            double rel_tol, double kkt_tol, int max_outer, double *work,
            int *iwork);

/* Thin orthonormalisation of the columns of the m x k row-major matrix Q
 * (Q[i*k + j] = row i of column j), in place, by modified Gram-Schmidt
 * applied twice ("twice is enough").  A column whose norm after both
 * passes is at most drop_tol times its original norm (or whose original
 * norm is 0) is dropped; the kept columns are compacted left in their
 * original order, the columns right of them are set to zero.  Returns the
 * number of columns kept, -2 for bad arguments (m < 1, k < 0, NULL Q with
 * k > 0, drop_tol < 0). */
int rl_orthonormalize(int m, int k, double *Q, double drop_tol);

/* Dense LU with partial pivoting of the n x n row-major A in place
 * (P A = L U, unit lower L below the diagonal, U on and above it);
 * piv[k] is the row swapped with row k at step k.  The factorisation runs
 * to the end even past a zero pivot.  Returns 0, k+1 for the first
 * exactly zero pivot at step k (U is singular; rl_lu_solve must not be
 * used), -2 for bad arguments. */
int rl_lu(int n, double *A, int *piv);

/* Solve A x = b with the factors of rl_lu; b is overwritten by x. */
void rl_lu_solve(int n, const double *LU, const int *piv, double *b);

#endif /* RL_ROM_LINALG_H */
